# The safety lines' backends beside the CAN master's (tests/can_drives) and the
# sim's (tests/runtime): RoutedDigitalIo, the lines of two backends as one
# (hal/), on two SimDigitalIo; and GpioLines (drivers/gpio, STEWART_WITH_CAN
# builds) against the real libgpiod of this machine: the refusals (no chip,
# a file that is not a chip, a build without libgpiod), and, where the kernel
# offers gpio-sim (configfs), real lines read and driven (else SKIP, with
# the reason).
stewart_add_gtest(stewart_routed_digital_io_test
  SOURCES routed_digital_io_test.cpp
  LIBS stewart::hal stewart::sim
  LABELS unit)
if(TARGET stewart_gpio)
  stewart_add_gtest(stewart_gpio_lines_test
    SOURCES gpio_lines_test.cpp
    LIBS stewart::gpio stewart::sim
    LABELS unit)
endif()
