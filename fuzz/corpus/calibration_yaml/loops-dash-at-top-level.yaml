%YAML:1.0
---ibration_time: "Wed Dec 15 22:45:18 2026"
nr_%ML::-idth142e
- 
es: 6
image_width: 640
image_height: 480
board_w%ML::-idth142e
- 
 n:+01, 2.3690192-627395479e+02 ]
decal_version: "0.1.0"
method: zhang
len477025775291e-01, 2.119
   data:
 [ 0., 0. ]
dis-}}}}}}}}}}}}}}}}}}}}}}}}