# procam_drivers: device interfaces and their real backends; depends on sched only.
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiodcxx)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
pkg_check_modules(LIBDRM REQUIRED IMPORTED_TARGET libdrm)
pkg_check_modules(GBM REQUIRED IMPORTED_TARGET gbm)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GLES REQUIRED IMPORTED_TARGET glesv2)
procam_add_library(procam_drivers ${CMAKE_CURRENT_SOURCE_DIR} RECURSE PCH std)
target_link_libraries(procam_drivers ${PROCAM_LIB_SCOPE} procam_sched PkgConfig::GPIOD
                      PkgConfig::LIBUSB PkgConfig::LIBCAMERA PkgConfig::LIBDRM PkgConfig::GBM
                      PkgConfig::EGL PkgConfig::GLES)
