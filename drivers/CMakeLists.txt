# The CAN servo-drive backend (SocketCAN, CANopen CiA 402) lands here; see README.md.
