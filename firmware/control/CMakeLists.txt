# Control laws: the paper's adaptive synchronised law (and the Sun et al. 2006
# fixed-gain variant), the PID and A-S baselines, and a factory by name; the
# parts of the runtime's control step around the law: the legs' friction fed
# forward and identified on line, the hold while the drives come up, and the
# one guard every force passes before it leaves for the drives.
add_library(stewart_control STATIC
  src/controller.cpp
  src/proposed.cpp
  src/pid.cpp
  src/adaptive_sync.cpp
  src/factory.cpp
  src/loop_analysis.cpp
  src/tuning.cpp
  src/friction.cpp
  src/payload.cpp
  src/hold.cpp
  src/output.cpp
  src/step.cpp)
add_library(stewart::control ALIAS stewart_control)
target_include_directories(stewart_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_control PUBLIC stewart::model)
stewart_warnings(stewart_control)
