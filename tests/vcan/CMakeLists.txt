# Tests against a real kernel CAN stack (vcan0, vcan1) inside a QEMU guest:
# tools/vcan-vm boots Debian's PREEMPT_RT kernel under TCG and runs a command
# on the host's own filesystem (see the top of tools/vcan-vm). Each test exits
# 77 (skipped, with a "SKIP:" reason) where QEMU or the kernel package is not
# available. One guest uses both cores of a small machine and boots in
# 5-20 s; python3-can alone takes 5-50 s to import under TCG, so the
# timeouts are generous.
#
# A further test here: COMMAND tools/vcan-vm --out <dir> --timeout <s> -- <program> [args],
# with the same properties (the harness's --timeout below the CTest TIMEOUT).
set(STEWART_VCAN_VM ${PROJECT_SOURCE_DIR}/tools/vcan-vm)

add_test(NAME vcan.smoke
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vcan_smoke.sh
    --out ${CMAKE_CURRENT_BINARY_DIR}/smoke --timeout 540)
set_tests_properties(vcan.smoke PROPERTIES
  LABELS "integration;vcan"
  SKIP_RETURN_CODE 77
  TIMEOUT 600
  PROCESSORS 2
  RESOURCE_LOCK vcan-vm
  ENVIRONMENT "VCAN_VM_TOOL=${STEWART_VCAN_VM}")

# The CAN backend on SocketCAN: stewartd + stewart-drive-sim on vcan0/vcan1,
# candump traces checked, faults injected with can-utils (can_loop_vcan.sh).
if(TARGET stewartd AND TARGET stewart-drive-sim)
  add_test(NAME vcan.can_loop
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/can_loop_vcan.sh
      --build ${CMAKE_BINARY_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/can_loop --timeout 840)
  set_tests_properties(vcan.can_loop PROPERTIES
    LABELS "integration;vcan;can"
    SKIP_RETURN_CODE 77
    TIMEOUT 900
    PROCESSORS 2
    RESOURCE_LOCK vcan-vm
    ENVIRONMENT "VCAN_VM_TOOL=${STEWART_VCAN_VM}")
endif()

# The safety lines' CiA 401 module on SocketCAN: the master-like script of
# tests/can_loop/io_module_peers_test.py against stewart-drive-sim
# --io-module and cia401_peer.py (Python's AF_CAN socket), all on vcan0.
# ~30 s with the boot.
if(TARGET stewart-drive-sim)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME vcan.io_module_peers
      COMMAND ${STEWART_VCAN_VM} --out ${CMAKE_CURRENT_BINARY_DIR}/io_module_peers --timeout 540
        -- python3 ${PROJECT_SOURCE_DIR}/tests/can_loop/io_module_peers_test.py
          --drive-sim $<TARGET_FILE:stewart-drive-sim> --config ${PROJECT_SOURCE_DIR}/firmware/config/stewartd.toml
          --python python3 --out ${CMAKE_CURRENT_BINARY_DIR}/io_module_peers/run --bus socketcan:vcan0)
    set_tests_properties(vcan.io_module_peers PROPERTIES
      LABELS "integration;vcan;can"
      SKIP_RETURN_CODE 77
      TIMEOUT 600
      PROCESSORS 2
      RESOURCE_LOCK vcan-vm)
  endif()
endif()

# The SocketCAN transport's own tests on a real vcan0 (natively they skip:
# this kernel has no CAN).
if(TARGET stewart_can_transport_test)
  add_test(NAME vcan.socketcan_transport
    COMMAND ${STEWART_VCAN_VM} --out ${CMAKE_CURRENT_BINARY_DIR}/socketcan_transport --timeout 540 --env STEWART_VCAN=vcan0
      -- $<TARGET_FILE:stewart_can_transport_test> --gtest_filter=SocketCan.*)
  set_tests_properties(vcan.socketcan_transport PROPERTIES
    LABELS "integration;vcan;can"
    SKIP_RETURN_CODE 77
    TIMEOUT 600
    PROCESSORS 2
    RESOURCE_LOCK vcan-vm
    FAIL_REGULAR_EXPRESSION "\\[  SKIPPED \\] [1-9][0-9]* test.*SocketCan\\.Vcan")
endif()

# The GPIO lines' row: GpioLines on a gpio-sim chip in the guest. Whether the
# guest kernel has gpio-sim is read from its config (tools/vcan-vm
# --kernel-config) before anything boots: Debian's 6.1 RT kernel has no
# CONFIG_GPIO_SIM, so today the row skips at once (77) and names the kernel
# and the option.
if(TARGET stewart_gpio_lines_test)
  add_test(NAME vcan.gpio_sim
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gpio_sim_vcan.sh
      --test $<TARGET_FILE:stewart_gpio_lines_test> --out ${CMAKE_CURRENT_BINARY_DIR}/gpio_sim --timeout 540)
  set_tests_properties(vcan.gpio_sim PROPERTIES
    LABELS "integration;vcan"
    SKIP_RETURN_CODE 77
    TIMEOUT 600
    PROCESSORS 2
    RESOURCE_LOCK vcan-vm
    ENVIRONMENT "VCAN_VM_TOOL=${STEWART_VCAN_VM}")
endif()
