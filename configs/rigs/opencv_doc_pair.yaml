# The opencv-doc chessboard pair (left01..14 / right01..14, 9x6 inner corners, square = 1 unit):
# stereomachine calibrate chessboard --list /usr/share/doc/opencv-doc/examples/data/stereo_calib.xml \
#     --names left,right --name "opencv-doc chessboard pair" -o configs/rigs/opencv_doc_pair.yaml
# Written by stereomachine calibrate chessboard: board 9x6 inner corners, square 1 (t in these units), 13 views.
# camera 0 'left': calibrateCamera RMS 0.407942 px over 13 views
# camera 1 'right': calibrateCamera RMS 0.457764 px over 13 views
# pair (left, right): stereoCalibrate RMS 0.446931 px over 13 views, rectified epipolar RMS 0.276487 px
name: opencv-doc chessboard pair
cameras:
  - name: left
    width: 640
    height: 480
    K: [[536.06450600977178, 0, 342.36862293482784], [0, 536.0071809716992, 235.53174146636155], [0, 0, 1]]
    distortion: [-0.26511877398021627, -0.046592972694605592, 0.0018317400757639256, -0.00031504406069709243, 0.25213894415323473]
    R: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    t: [0, 0, 0]
    images: [left01.jpg, left02.jpg, left03.jpg, left04.jpg, left05.jpg, left06.jpg, left07.jpg, left08.jpg, left09.jpg, left11.jpg, left12.jpg, left13.jpg, left14.jpg]
  - name: right
    width: 640
    height: 480
    K: [[542.34012483882611, 0, 328.32575055484131], [0, 541.60124945696816, 246.95310241153831], [0, 0, 1]]
    distortion: [-0.28059253361629571, 0.10444216642069862, -0.00055869201039871711, 0.0012990850075100798, -0.023837090903908183]
    R: [[0.99998527931351455, 0.0041282199459514004, 0.0035212151809035246], [-0.004127199673859344, 0.99999143898001164, -0.00029696723356097615], [-0.0035224109817668567, 0.00028243010385323462, 0.99999375640756472]]
    t: [-3.344203925883678, 0.041700462481779256, 0.052817085666235143]
    images: [right01.jpg, right02.jpg, right03.jpg, right04.jpg, right05.jpg, right06.jpg, right07.jpg, right08.jpg, right09.jpg, right11.jpg, right12.jpg, right13.jpg, right14.jpg]
