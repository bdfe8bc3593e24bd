# The CAN closed loop through the real programs, and the bus-trace checker.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_FOUND)
  message(STATUS "tests/can_loop: no python3; the CAN closed-loop tests are not registered")
  return()
endif()

add_test(NAME can_loop.trace_check COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/trace_check_test.py)
set_tests_properties(can_loop.trace_check PROPERTIES LABELS "unit" TIMEOUT 60)

if(TARGET stewart-drive-sim)
  # The safety lines' CiA 401 module, two implementations that share no
  # code: stewart-drive-sim --io-module (C++) and cia401_peer.py (Python,
  # from the specifications), each run through the same master-like script
  # on its own user-space bus (boot, identity, the master's mapping, inputs on
  # change and at the 100 ms event timer, outputs at SYNC, outputs 0 when the
  # master's heartbeat stops and on leaving operational, the records).
  # SYNC-paced by SDO round trips: ~1-3 s each.
  add_test(NAME can_loop.io_module_peers
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/io_module_peers_test.py
      --drive-sim $<TARGET_FILE:stewart-drive-sim> --config ${PROJECT_SOURCE_DIR}/firmware/config/stewartd.toml
      --python ${Python3_EXECUTABLE} --out ${CMAKE_CURRENT_BINARY_DIR}/io_module_peers)
  set_tests_properties(can_loop.io_module_peers PROPERTIES LABELS "integration;can" TIMEOUT 180)
endif()

if(TARGET stewartd AND TARGET stewart-drive-sim)
  # stewartd (CAN backend, lockstep on the SYNCs) and stewart-drive-sim on the
  # user-space bus, the drives configured at boot from their profile
  # (firmware/config/drives/stewart-drive-sim.dcf, written and read back),
  # track the paper trajectory with the drives' own velocity
  # (0x606C in TPDO2: three buses of two drives, the most that fits 1 kHz);
  # the direct sim backend with the same one-cycle delay and exact velocity
  # runs next to it; CAN within 1.5x of it, and no force chatter in the park
  # descent (cycle-to-cycle change <= 300 N RMS; the old gains: 3 kN).
  add_test(NAME can_loop.paper_udp
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/paper_udp --speed max --compare-sim --ratio 1.5 --velocity-pdo
      --bus udp:${CMAKE_CURRENT_BINARY_DIR}/paper_udp/bus0 --bus udp:${CMAKE_CURRENT_BINARY_DIR}/paper_udp/bus1
      --bus udp:${CMAKE_CURRENT_BINARY_DIR}/paper_udp/bus2 --max-force-step-rms 300
      --dcf ${PROJECT_SOURCE_DIR}/firmware/config/drives/stewart-drive-sim.dcf)
  set_tests_properties(can_loop.paper_udp PROPERTIES LABELS "integration;can" TIMEOUT 300)
  # The same CAN run against the sim backend whose drives estimate their
  # velocity from the positions they report ([sim.sensor] velocity =
  # "estimated"), with the observer the master uses without 0x606C: the two
  # backends agree (within 1.5x) on the same sensor path.
  add_test(NAME can_loop.paper_udp_estimated
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/paper_udp_estimated --speed max --compare-sim --sim-velocity estimated --ratio 1.5
      --max-force-step-rms 300 --watch node-guarding)
  set_tests_properties(can_loop.paper_udp_estimated PROPERTIES LABELS "integration;can" TIMEOUT 300)
  # What rides on the drive simulator's plant and stewartd's configuration
  # does not say (1.3 x the platform's mass, its centre of mass at [0.2,
  # -0.1, 0] m): stewartd identifies it over CAN, as on the sim backend,
  # within 3 % and 10 mm, from the rise and the hold at neutral alone (8 s
  # of loop time: engage, rise, park; measured 1582.0 kg, 1.0000 of the
  # plant's, 1 mm).
  add_test(NAME can_loop.payload_udp
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/payload_udp --speed max --duration 8 --sim-payload 1.3,0.2,-0.1,0 --expect-payload)
  set_tests_properties(can_loop.payload_udp PROPERTIES LABELS "integration;can" TIMEOUT 300)
  # The shipped one-bus configuration: six drives on one bus at 500 Hz,
  # positions only (firmware/config/stewartd-can-udp-500.toml as it is, its
  # bus moved into the build tree): the paper trajectory, within the
  # tracking the sweep measures for 500 Hz with an estimated velocity
  # (1.21 mm with the model feedforward, 6.1 mm with the decentralised one;
  # README, Robustness; bound 1.6 mm, the model's 1.3 mm target for an
  # estimated velocity with a little margin) and the 500 Hz force-step bound
  # (600 N).
  add_test(NAME can_loop.one_bus_500hz
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --base-config ${PROJECT_SOURCE_DIR}/firmware/config/stewartd-can-udp-500.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/one_bus_500hz --speed max --compare-sim --sim-velocity estimated --ratio 1.5
      --max-dq 1.6 --max-force-step-rms 600)
  set_tests_properties(can_loop.one_bus_500hz PROPERTIES LABELS "integration;can" TIMEOUT 300)
  # stewartd against six CiA 402 drives that share no code with the master or
  # with stewart-drive-sim (cia402_peer.py: Python, written from CiA 301/402 and
  # docs/can-backend.md). The peer's legs never move: the master must boot the
  # drives as documented, enable them, command torque, latch following-error
  # and quick-stop/disable them (exit 1). ~1 s idle; the script bounds stewartd
  # at 60 s (a hang), the peer at 90 s, so 180 s is only the last resort.
  # stewartd --calibrate-zero against the simulated drives (offsets of their
  # own; the plant on a "fixture" at the park pose): refused while the plant
  # settles, then the drives' offsets, a change beyond --zero-tolerance
  # refused naming the legs (zero_calibration_test.py). ~3 s.
  add_test(NAME can_loop.zero_calibration
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/zero_calibration_test.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/zero_calibration)
  set_tests_properties(can_loop.zero_calibration PROPERTIES LABELS "integration;can" TIMEOUT 300)
  # stewartd --home (CiA 402 mode 6) against drives with incremental encoders
  # and home switches 29 mm above park: refused before homing
  # (forward-kinematics), all six legs homed together, then the paper run
  # tracks on the homed drives; with leg 3 seized every drive is stopped at
  # once, naming leg 3 (homing_test.py). ~6 s.
  add_test(NAME can_loop.homing
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/homing_test.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/homing)
  set_tests_properties(can_loop.homing PROPERTIES LABELS "integration;can" TIMEOUT 300)
  # Drives as real ones may be (stewart-drive-sim's knobs): leg 2 without
  # 0x1016 (it runs with drive_watches_master = "none", loudly), leg 3 taking
  # 1.5 s to enable (enable_timeout 2 s; the enabled legs hold the platform
  # meanwhile, within 2 mm), leg 4 sending no boot-up message (found by the
  # SDO probe of 0x1000); and the same drives with the default watch, which
  # the boot refuses, naming the way out. ~3 s and ~1 s.
  set(_quirks --drive-fault no-object@0:2:0x1016 --drive-fault slow-enable@0:3:1.5 --drive-fault no-boot-up@0:4)
  add_test(NAME can_loop.quirky_drives
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/quirky --speed max --duration 8
      --bus udp:${CMAKE_CURRENT_BINARY_DIR}/quirky/bus0 --bus udp:${CMAKE_CURRENT_BINARY_DIR}/quirky/bus1
      --watch heartbeat,none,heartbeat,heartbeat,heartbeat,heartbeat --enable-timeout 2.0 ${_quirks} --max-wait-motion 2.0
      "--expect-text=NOTE: leg 4's drive sent no boot-up message"
      "--expect-text=WARNING: leg 2: drive_watches_master = \"none\"")
  add_test(NAME can_loop.quirky_drives_refused
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/quirky_refused --speed max --duration 8
      --bus udp:${CMAKE_CURRENT_BINARY_DIR}/quirky_refused/bus0 --bus udp:${CMAKE_CURRENT_BINARY_DIR}/quirky_refused/bus1
      ${_quirks} --expect-exit 1 --refused-at-boot
      "--expect-text=SDO write 0x1016 sub 1" "--expect-text=drive_watches_master = \"none\" runs it without")
  set_tests_properties(can_loop.quirky_drives can_loop.quirky_drives_refused PROPERTIES LABELS "integration;can" TIMEOUT 300)
  add_test(NAME can_loop.independent_peer
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/independent_peer_test.py
      --stewartd $<TARGET_FILE:stewartd> --python ${Python3_EXECUTABLE}
      --base-config ${PROJECT_SOURCE_DIR}/firmware/config/stewartd-can-udp.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/independent_peer)
  set_tests_properties(can_loop.independent_peer PROPERTIES LABELS "integration;can" TIMEOUT 180)
endif()

if(TARGET stewartd AND TARGET stewart-drive-sim AND TARGET stewart-can)
  # A foreign EMCY on leg 1's id, sent from outside the firmware while it
  # tracks: a drive fault on leg 1, the platform stops, exit 1, log complete.
  # Lockstep runs ~10x faster than the wall clock and the sender starts once
  # ENGAGED shows in the log: --duration 40 keeps ENGAGED long enough in
  # wall time (with 8 the run could be over first on a loaded machine); the
  # fault ends the run anyway.
  add_test(NAME can_loop.foreign_emcy_udp
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --out ${CMAKE_CURRENT_BINARY_DIR}/foreign_emcy_udp --speed max --duration 40
      --during 0 --expect-exit 1 --expect-fault "drive-fault on leg 1"
      -- $<TARGET_FILE:stewart-can> send udp:${CMAKE_CURRENT_BINARY_DIR}/foreign_emcy_udp/bus0 "081#1023010000000000")
  set_tests_properties(can_loop.foreign_emcy_udp PROPERTIES LABELS "integration;can" TIMEOUT 300)
  # stewartd boots and runs three times (neutral_sine.csv, 0.3 s each) on
  # stewartd-can-udp.toml's buses while two `stewart-can dump`s listen on
  # bus 0, one stopped (SIGSTOP), one reading: every run boots and exits 0,
  # stewartd receives as many frames on bus 0 as on bus 1 (nothing
  # repeated), no send of the drive simulator is refused. ~4 s.
  add_test(NAME can_loop.listener_boot
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/listener_boot_test.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim> --stewart-can $<TARGET_FILE:stewart-can>
      --base-config ${PROJECT_SOURCE_DIR}/firmware/config/stewartd-can-udp.toml
      --trajectory ${CMAKE_CURRENT_SOURCE_DIR}/neutral_sine.csv --out ${CMAKE_CURRENT_BINARY_DIR}/listener_boot)
  set_tests_properties(can_loop.listener_boot PROPERTIES LABELS "integration;can" TIMEOUT 120)
  # stewartd --brake-test on CAN drives, the bus decoded (0x60FE set brake
  # around every enable), beside the sim backend's figures: brakes that
  # hold, leg 3's worn brake (brake-slip), leg 2 without 0x60FE (refused, no
  # drive enabled, leg 1's brake released again). ~10 s.
  add_test(NAME can_loop.brake_test
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/brake_test_test.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim> --stewart-can $<TARGET_FILE:stewart-can>
      --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml --out ${CMAKE_CURRENT_BINARY_DIR}/brake_test)
  set_tests_properties(can_loop.brake_test PROPERTIES LABELS "integration;can" TIMEOUT 180)
  # stewartd against the independent CiA 401 module peer (cia401_peer.py,
  # node 20 on bus 0: the emergency-stop chain and a gate interlock), the
  # drives played by stewart-drive-sim without --io-module; bus 0 dumped and
  # decoded (io_peer_master_test.py): healthy lines (boot, engage, track,
  # park, exit 0), the chain opened while ENGAGED (emergency-stop, the drives
  # disabled, exit 1), the gate opened (a park, exit 0), the module silent
  # (its lines open: emergency-stop, exit 1); from the module's TPDO1 to the
  # first reaction command, in SYNCs, bounded at 20 ms. Four lockstep runs,
  # ~20 s (~40 s on a loaded machine); each wait bounded in the script.
  add_test(NAME can_loop.io_peer_master
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/io_peer_master_test.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim> --stewart-can $<TARGET_FILE:stewart-can>
      --python ${Python3_EXECUTABLE} --platform ${PROJECT_SOURCE_DIR}/firmware/config/platforms/reference.toml
      --trajectory ${CMAKE_CURRENT_SOURCE_DIR}/neutral_sine.csv --out ${CMAKE_CURRENT_BINARY_DIR}/io_peer_master)
  set_tests_properties(can_loop.io_peer_master PROPERTIES LABELS "integration;can" TIMEOUT 240)
  # stewartd on CAN with a [safety] GPIO line it cannot have (a chip that is
  # not there; /dev/null, which is no chip): exit 2, the line named with the
  # configuration file, its name, its source and the errno text, "nothing was
  # enabled", and not one frame of the master on either bus (two dumps); the
  # same configuration without the GPIO line boots and runs (the dumps hear
  # it). No GPIO chip is needed: none of these machines has one. ~2 s.
  add_test(NAME can_loop.safety_gpio_refused
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gpio_refused_test.py
      --stewartd $<TARGET_FILE:stewartd> --drive-sim $<TARGET_FILE:stewart-drive-sim> --stewart-can $<TARGET_FILE:stewart-can>
      --base-config ${PROJECT_SOURCE_DIR}/firmware/config/stewartd-can-udp.toml
      --trajectory ${CMAKE_CURRENT_SOURCE_DIR}/neutral_sine.csv --out ${CMAKE_CURRENT_BINARY_DIR}/safety_gpio_refused
      --gpio ${STEWART_WITH_GPIO})
  set_tests_properties(can_loop.safety_gpio_refused PROPERTIES LABELS "integration;can" TIMEOUT 120)
endif()
