# board/ — what differs per board, as data: the profile, the systemd unit, the udev rule and the
# firmware config line. Tested here: the unit passes `systemd-analyze verify` (with ExecStart
# pointed at the built binary, since nothing is installed on the build machine).
if(FS_BUILD_TESTS)
  find_program(SYSTEMD_ANALYZE systemd-analyze)
  if(SYSTEMD_ANALYZE)
    set(unit ${CMAKE_CURRENT_BINARY_DIR}/verify/fingersight.service)
    add_test(NAME board_unit_passes_systemd_analyze_verify
             COMMAND sh -c "mkdir -p ${CMAKE_CURRENT_BINARY_DIR}/verify && sed 's#/usr/bin/fingersight#$<TARGET_FILE:fingersight>#g' ${CMAKE_CURRENT_SOURCE_DIR}/rpi4/fingersight.service > ${unit} && ${SYSTEMD_ANALYZE} verify ${unit} && echo unit verified")
    set_tests_properties(board_unit_passes_systemd_analyze_verify PROPERTIES
                         FAIL_REGULAR_EXPRESSION "[Uu]nknown|[Ii]gnoring|not executable")
    # The setup page's drop-in, read from fingersight.service.d/ beside the unit.
    set(web_dir ${CMAKE_CURRENT_BINARY_DIR}/verify-web)
    add_test(NAME board_web_dropin_passes_systemd_analyze_verify
             COMMAND sh -c "mkdir -p ${web_dir}/fingersight.service.d && sed 's#/usr/bin/fingersight#$<TARGET_FILE:fingersight>#g' ${CMAKE_CURRENT_SOURCE_DIR}/rpi4/fingersight.service > ${web_dir}/fingersight.service && cp ${CMAKE_CURRENT_SOURCE_DIR}/rpi4/fingersight-web.conf ${web_dir}/fingersight.service.d/web.conf && ${SYSTEMD_ANALYZE} verify ${web_dir}/fingersight.service && echo unit and drop-in verified")
    set_tests_properties(board_web_dropin_passes_systemd_analyze_verify PROPERTIES
                         FAIL_REGULAR_EXPRESSION "[Uu]nknown|[Ii]gnoring|not executable")
    # The voice's drop-in (ALSA's devices, the audio group), the same way.
    set(voice_dir ${CMAKE_CURRENT_BINARY_DIR}/verify-voice)
    add_test(NAME board_voice_dropin_passes_systemd_analyze_verify
             COMMAND sh -c "mkdir -p ${voice_dir}/fingersight.service.d && sed 's#/usr/bin/fingersight#$<TARGET_FILE:fingersight>#g' ${CMAKE_CURRENT_SOURCE_DIR}/rpi4/fingersight.service > ${voice_dir}/fingersight.service && cp ${CMAKE_CURRENT_SOURCE_DIR}/rpi4/fingersight-voice.conf ${voice_dir}/fingersight.service.d/voice.conf && ${SYSTEMD_ANALYZE} verify ${voice_dir}/fingersight.service && echo unit and drop-in verified")
    set_tests_properties(board_voice_dropin_passes_systemd_analyze_verify PROPERTIES
                         FAIL_REGULAR_EXPRESSION "[Uu]nknown|[Ii]gnoring|not executable")
    # The shipped unit's sandbox, as `systemd-analyze security` rates it with the page and the
    # voice off: at most 3.0 of 10 (--threshold counts in tenths; it fails above).
    set(security_dir ${CMAKE_CURRENT_BINARY_DIR}/verify-security)
    add_test(NAME board_unit_security_exposure_at_most_3
             COMMAND sh -c "mkdir -p ${security_dir} && cp ${CMAKE_CURRENT_SOURCE_DIR}/rpi4/fingersight.service ${security_dir}/ && { ${SYSTEMD_ANALYZE} security --offline=yes --threshold=30 ${security_dir}/fingersight.service > ${security_dir}/report.txt 2>&1; r=$?; tail -1 ${security_dir}/report.txt; exit $r; }")
  endif()
endif()

# Where the board files go (the unit's ExecStart expects the prefix /usr, as Debian packages
# use). The profile goes to /etc as the deployer's to edit; a package marks it a conffile.
install(FILES rpi4.toml DESTINATION /etc/fingersight RENAME fingersight.toml)
install(FILES rpi4/fingersight.service DESTINATION lib/systemd/system)
install(FILES rpi4/99-fingersight.rules DESTINATION lib/udev/rules.d)
# The Pi 5 and Zero 2 W profiles beside it: on those boards, copy one over
# /etc/fingersight/fingersight.toml.
install(FILES rpi4.toml rpi5.toml zero2w.toml rpi4/config.txt
        DESTINATION share/doc/fingersight/board)
# The setup page's and the voice's drop-ins: documentation, copied to
# /etc/systemd/system/fingersight.service.d/ only while the page or the voice is wanted (README
# "Setup page", "On the board").
install(FILES rpi4/fingersight-web.conf rpi4/fingersight-voice.conf
        DESTINATION share/doc/fingersight/board)
