# The CANopen master and the CiA 402 drives (drivers/drives) against
# in-process drives (fake_bus.hpp: drive_sim::SimulatedDrive, the drive model
# stewart-drive-sim runs): SDO, boot, enable, faults,
# link faults, scaling, bus load, back-pressure, velocity from positions,
# allocations.
stewart_add_gtest(stewart_can_drives_test
  SOURCES sdo_boot_test.cpp cyclic_test.cpp scaling_load_test.cpp velocity_test.cpp safety_lines_test.cpp
  LIBS stewart::drives stewart::drive_sim stewart::estimation
  LABELS unit)
stewart_add_gtest(stewart_can_drives_alloc_test
  SOURCES alloc_test.cpp
  LIBS stewart::drives stewart::drive_sim
  LABELS unit)
