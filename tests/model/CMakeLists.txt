stewart_add_gtest(stewart_model_test
  SOURCES kinematics_test.cpp dynamics_test.cpp forward_terms_test.cpp dynamics_reference.cpp
  LIBS stewart::model)
