// Preloaded into fingersight for libcamera in the guest: there is no udevd, so libudev's
// enumeration finds nothing; udev_new() returning NULL makes libcamera fall back to its sysfs
// device enumerator, which finds the vimc media device.
struct udev;
struct udev* udev_new(void) { return 0; }
