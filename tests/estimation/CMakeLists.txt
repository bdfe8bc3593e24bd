# The velocity observer (firmware/estimation): bias, lag, gain and phase,
# noise against the formulas and the old three-point parabola. Fast and
# without a label of its own, so the ASan and aarch64 stages run it too.
stewart_add_gtest(stewart_estimation_test
  SOURCES velocity_observer_test.cpp
  LIBS stewart::estimation)
