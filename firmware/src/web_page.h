// The setup page's one page (web_page.cc), served from the binary: no file is read from disk.
#pragma once

namespace fs::firmware {

extern const char kSetupPage[];

}  // namespace fs::firmware
