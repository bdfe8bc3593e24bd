stewart_add_gtest(stewart_model_test
  SOURCES kinematics_test.cpp dynamics_test.cpp
  LIBS stewart::model)
