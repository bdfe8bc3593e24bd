add_library(stewart_model STATIC
  src/types.cpp
  src/platform.cpp
  src/kinematics.cpp
  src/dynamics.cpp)
add_library(stewart::model ALIAS stewart_model)
target_include_directories(stewart_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_model PUBLIC stewart::common Eigen3::Eigen)
stewart_warnings(stewart_model)
