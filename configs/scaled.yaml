# A scaled board: 640x480, 3 cameras, 64 disparities split across 4 matching chains (gc, sad,
# ssad, min_find with 16 disparities each, 8 lanes) and a merge stage, at 200 MHz. Sweep the
# chain count with: stereomachine sweep --board configs/scaled.yaml --set matching.chains=1,2,4
name: scaled
board:
  clock_mhz: 200
  frames: 3
cameras:
  count: 3
  width: 640
  height: 480
  pixel_clock_mhz: 200     # cameras at the board clock (a frame store in front would do the same)
  h_blank: 32
  v_blank: 16
pipeline:
  disparities: 64
  window: 13
fifo_depth: 8
crossbar:
  link_width: 256
  latency: 1
matching:
  chains: 4
  split: disparity
  lanes: 8
