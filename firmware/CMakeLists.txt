# The firmware's layers, bottom up (docs/architecture.md): common and config
# (shared by all), model, estimation, trajectory, cueing (the washout), control, the runtime, the
# host interface. The composition root and the programs that join the runtime
# to the backends (stewartd, sweep, stewartctl, apps) are added by the
# top-level CMakeLists.txt after sim_hal/ and drivers/.
add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(config)
add_subdirectory(estimation)
add_subdirectory(trajectory)
add_subdirectory(cueing)
add_subdirectory(control)
add_subdirectory(runtime)
add_subdirectory(host)
