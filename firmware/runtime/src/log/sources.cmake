# Log area: the SPSC log ring, the CSV log writer thread, the terminal status line.
list(APPEND STEWART_RUNTIME_SOURCES
  src/log/log_ring.cpp
  src/log/log_writer.cpp
  src/log/status_line.cpp)
