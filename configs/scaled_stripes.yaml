# The scaled board with the image split into 4 stripes instead of the disparity range: each chain
# matches 120 rows (plus the 6-row SSAD window overlap above and below) over all 64 disparities.
name: scaled_stripes
board:
  clock_mhz: 200
  frames: 3
cameras:
  count: 3
  width: 640
  height: 480
  pixel_clock_mhz: 200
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
  split: stripe
  lanes: 8
