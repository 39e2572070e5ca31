# The default board, at the geometry of `stereomachine run` on the built-in scene: 3 cameras in a
# line, 384x288, 32 disparities, window 13, one matching chain of 8 lanes at 100 MHz.
# docs/board.md explains every field.
name: default
board:
  clock_mhz: 100
  frames: 3
cameras:
  count: 3
  width: 384
  height: 288
  pixel_clock_mhz: 40      # a fast digital sensor: the board, not the camera, sets the frame rate
  h_blank: 16
  v_blank: 8
  mode: trigger
pipeline:
  disparities: 32
  window: 13
  log_size: 11
  log_sigma: 1.0
  compress_scale: 700
fifo_depth: 4
crossbar:
  link_width: 256
  latency: 1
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
  - {name: gc0, module: gc, lanes: 8, disparities: [0, 32]}
  - {name: sad0, module: sad}
  - {name: ssad0, module: ssad}
  - {name: mf0, module: min_find}
  - {name: link, module: dsp_link}
