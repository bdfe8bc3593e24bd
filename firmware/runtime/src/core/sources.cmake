list(APPEND STEWART_RUNTIME_SOURCES src/core/motion.cpp src/core/runtime.cpp src/core/loop.cpp src/core/monitors.cpp)
