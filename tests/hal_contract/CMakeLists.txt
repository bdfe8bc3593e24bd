# The HAL's output contract on each backend (contract_test.cpp): the same
# scenarios on the sim backend and on the CAN backend against
# stewart-drive-sim over the user-space bus, asserted from what the drives
# received. The sim binary is a unit test (every build runs it); the CAN one
# starts stewart-drive-sim and is an integration test.
stewart_add_gtest(hal_contract_sim_test
  SOURCES contract_test.cpp contract.cpp
  LIBS stewart::daemon stewart::sim)
target_compile_definitions(hal_contract_sim_test PRIVATE STEWART_CONTRACT_BACKEND="sim" STEWART_CONTRACT_CAN=0
                           STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(STEWART_WITH_CAN AND STEWART_BUILD_TOOLS)
  stewart_add_gtest(hal_contract_can_test
    SOURCES contract_test.cpp contract.cpp drive_record.cpp
    LIBS stewart::daemon stewart::sim stewart::canopen stewart::can_backend
    LABELS integration)
  target_compile_definitions(hal_contract_can_test PRIVATE STEWART_CONTRACT_BACKEND="can" STEWART_CONTRACT_CAN=1
                             STEWART_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             STEWART_DRIVE_SIM_BIN="$<TARGET_FILE:stewart-drive-sim>")
  add_dependencies(hal_contract_can_test stewart-drive-sim)
endif()
