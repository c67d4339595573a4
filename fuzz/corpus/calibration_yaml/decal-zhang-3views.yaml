%YAML:1.0
---
calibration_time: "Wed Dec 16 22:45:18 2026"
nr_of_frames: 3
nframes: 3
image_width: 640
image_height: 480
board_width: 11
board_height: 8
square_size: 20.
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 2.8421342427141082e+02, -4.2287877527647071e+00,
       3.4518165136681415e+02, 0., 2.7145693698961088e+02,
       2.4015102903533872e+02, 0., 0., 1. ]
# OpenCV k1 k2 p1 p2 k3 k4 k5 k6, fitted to the native distortion model
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 8
   dt: d
   data: [ -1.6894477025575291e-01, 2.1190952087368483e-02, 0., 0., 0.,
       0., 0., 0. ]
avg_reprojection_error: 8.8813016044898463e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 7.4496212638297998e-01, 8.6285717396759565e-01,
       1.0346894639923876e+00 ]
# rvec, tvec per view: board -> camera (OpenCV convention)
extrinsic_parameters: !!opencv-matrix
   rows: 3
   cols: 6
   dt: d
   data: [ 1.7057494016265176e-01, 1.9168214738947964e-01,
       -2.3954306280074569e-01, -2.3946018963574451e+02,
       -6.1745058822075045e+01, 1.4534203131430891e+02,
       -8.8094339649317666e-01, 4.0527329433844173e-01,
       2.8389498609135438e-01, -6.6628001479415246e+01,
       -8.4596980129482262e+01, 3.0231161171406359e+02,
       -4.5629163874739753e-01, -1.0743134132257046e-01,
       2.0565994936305107e-01, 9.7301252940008567e+01,
       4.2664180716935142e+01, 2.3690192627395479e+02 ]
decal_version: "0.1.0"
method: zhang
length_unit: mm
distortion_model: poly-r2-r4
# distortion_params: k1 k2
distortion_params: !!opencv-matrix
   rows: 1
   cols: 2
   dt: d
   data: [ -1.6894477025575291e-01, 2.1190952087368483e-02 ]
distortion_center: !!opencv-matrix
   rows: 1
   cols: 2
   dt: d
   data: [ 0., 0. ]
distortion_domain: normalized
opencv_fit_rms_px: 1.6355757818958059e+00
opencv_fit_max_px: 3.4664695801653238e+00
image_names:
   - "train-000.png"
   - "train-001.png"
   - "train-002.png"
per_view_outliers: !!opencv-matrix
   rows: 3
   cols: 1
   dt: i
   data: [ 1, 0, 2 ]
