# Close to the CMU Video-Rate Multi-Baseline Stereo Machine (Kanade et al., 1996): 6 cameras,
# 256x240, 16 disparities, NTSC-like camera timing (30 frames/s). The machine was rated at
# 30 million point-disparities per second at 30 frames/s: 256 x 240 x 16 x 30 = 29.5 M.
# One disparity per cycle (1 lane) at 33 MHz keeps up with the cameras.
name: cmu1996
board:
  clock_mhz: 33
  frames: 3
cameras:
  count: 6
  width: 256
  height: 240
  pixel_clock_mhz: 2.5     # 318 x 262 pixel clocks per frame -> 30.0 frames/s
  h_blank: 62
  v_blank: 22
  mode: live               # free-running cameras: a frame that finds no free buffer is dropped
pipeline:
  disparities: 16
  window: 13
fifo_depth: 8
# The real machine's cost (Williamson, "A High-Performance Vision System for Obstacle Detection",
# 1998, section 3.6), set beside the cost estimate of the report (docs/cost.md).
reference:
  what: CMU video-rate stereo machine
  power_w: 400
  note: "over 400 W, a 9U VME cage, about $100K a copy"
crossbar:
  link_width: 96
  latency: 2
  routes:
    - {from: dig.out, to: front.in}
    - {from: front.out, to: gc0.in}
    - {from: gc0.out, to: sad0.in}
    - {from: sad0.out, to: ssad0.in}
    - {from: ssad0.out, to: mf0.in}
    - {from: mf0.out, to: link.in}
slots:
  - {name: dig, module: digitizer}
  - {name: front, module: front}
  - {name: gc0, module: gc, lanes: 1, disparities: [0, 16]}
  - {name: sad0, module: sad}
  - {name: ssad0, module: ssad}
  - {name: mf0, module: min_find}
  - {name: link, module: dsp_link}
