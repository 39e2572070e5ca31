# The highway machine of `stereomachine detect`: 3 cameras (line or L rig), 640x480, 48 planes,
# window 7, one matching chain of 8 lanes at 100 MHz: about 54 whole frames/s. The cameras are
# fast global-shutter sensors (80 MHz pixel clock, up to 250 frames/s), so that a frame that
# matches less (a region and a plane range, the tracking mode) can run faster than a whole one:
# with slower cameras the camera is the limit and tracking buys no frame rate (the report's
# limit says so). docs/board.md explains every field; docs/postprocessing.md "Tracking" uses it.
name: highway
board:
  clock_mhz: 100
  frames: 3
cameras:
  count: 3
  width: 640
  height: 480
  pixel_clock_mhz: 80
  h_blank: 16
  v_blank: 8
  mode: trigger
pipeline:
  disparities: 48
  window: 7
  log_size: 11
  log_sigma: 1.0
  compress_scale: 700
fifo_depth: 4
matching:
  chains: 1
  lanes: 8
