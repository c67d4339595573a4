// Diagnostic plots of a calibration ("decal calibrate --plots DIR"), PNG drawn with OpenCV.
//
//   residuals.png           every corner's reprojection residual e = q_detected - q_model as
//                           a vector from the corner, magnified (the scale bar gives the
//                           length of a round number of pixels), one colour per view;
//                           corners beyond the outlier threshold (core/calibrate/outliers.h) magenta.
//   residual_magnitude.png  RMS of |e| in cells of the imager (inliers only), colour bar in
//                           px; cells without corners grey.
//   distortion.png          the distortion field: grey arrows q_d -> q_o on a 24 x 18 grid
//                           over the imager, q_o = K x, x = unproject(q_d) the ideal
//                           pin-hole point; and, as in Ricolfe-Viala 2013 Fig. 3, the
//                           corners of one view (the one spanning the largest area) detected
//                           blue, corrected red; the image outline; the CAI circle (radius
//                           cai_radius_px about the image centre) when the paper correction
//                           ran. Corrected points farther than one image size from the centre are left out.
//   uncertainty.png         the projection 1-sigma of rays (core/calibrate/uncertainty.h) as a heat
//                           map, the used corners and the valid-intrinsics region (when computed).
// The canvases are kPlotWidth px wide (the imager, or for distortion.png the region holding
// the points, scaled to that width). Files are written atomically (core/io/atomic_file.h).
#pragma once
#include <string>
#include <vector>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

constexpr int kPlotWidth = 1200;

// Creates `dir` if needed and writes the three plots; returns their paths. `obs` are the
// calibration views (cal.poses follows obs.views). Throws InputError if a file cannot be
// written.
std::vector<std::string> write_plots(const std::string& dir, const Calibration& cal, const Board& board,
                                     const Observations& obs);

}  // namespace decal
