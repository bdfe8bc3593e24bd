# On-board motion cueing: the classical washout (Reid & Nahon) that turns a
# host's specific force and angular rate (MDA mode) into a pose about
# neutral, and the envelope scaling toward neutral. step() runs in the
# control loop (allocation-free); the [washout] reader is start-up code.
add_library(stewart_cueing STATIC src/washout.cpp src/washout_config.cpp src/manoeuvres.cpp)
add_library(stewart::cueing ALIAS stewart_cueing)
target_include_directories(stewart_cueing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stewart_cueing PUBLIC stewart::model stewart::config Eigen3::Eigen)
stewart_warnings(stewart_cueing)
