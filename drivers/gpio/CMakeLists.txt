# stewart_gpio: the controller's own GPIO lines as [safety] lines
# (hal::DigitalIo), through Debian's libgpiod (libgpiod-dev, v1 API; tools/deps
# installs it). STEWART_WITH_GPIO is ON where pkg-config finds libgpiod in a
# native build; the aarch64 cross build has no arm64 libgpiod and builds it
# OFF: then the same class compiles from gpio_lines_none.cpp, and its
# configure() refuses a GPIO line, saying that this build cannot read it.
stewart_native_package(GPIOD libgpiod)
option(STEWART_WITH_GPIO "Read [safety] GPIO lines through libgpiod (default: ON where pkg-config finds libgpiod)" ${GPIOD_USABLE})
if(STEWART_WITH_GPIO AND NOT GPIOD_USABLE)
  message(FATAL_ERROR "STEWART_WITH_GPIO is ON but libgpiod was not found by pkg-config (a native build only): install the Debian "
                      "package libgpiod-dev (tools/deps does it), or configure with -DSTEWART_WITH_GPIO=OFF")
endif()

if(STEWART_WITH_GPIO)
  add_library(stewart_gpio STATIC src/gpio_lines.cpp)
  target_link_libraries(stewart_gpio PRIVATE PkgConfig::GPIOD)
  message(STATUS "stewart_gpio: libgpiod ${GPIOD_VERSION} found: GPIO lines are read (STEWART_WITH_GPIO=ON)")
else()
  add_library(stewart_gpio STATIC src/gpio_lines_none.cpp)
  message(STATUS "stewart_gpio: no libgpiod (STEWART_WITH_GPIO=OFF): a [safety] GPIO line is refused at start")
endif()
add_library(stewart::gpio ALIAS stewart_gpio)
target_include_directories(stewart_gpio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_gpio PUBLIC stewart::hal)
stewart_warnings(stewart_gpio)
