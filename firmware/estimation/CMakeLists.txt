# stewart_estimation: state estimation from the drives' samples, with no
# dependency (the CAN master and the simulated drives both link it): the
# velocity observer for quantised positions.
add_library(stewart_estimation STATIC src/velocity_observer.cpp)
add_library(stewart::estimation ALIAS stewart_estimation)
target_include_directories(stewart_estimation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
stewart_warnings(stewart_estimation)
