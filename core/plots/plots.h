// Diagnostic plots of a calibration ("decal calibrate --plots DIR"), PNG drawn with OpenCV.
// Each has ticks in image pixels along its left and bottom borders, a title wrapped to fit
// (long image names shortened with "...") and a legend below saying what every mark means.
//
//   residuals.png           every corner's reprojection residual e = q_detected - q_model as
//                           a vector from the corner, magnified (the legend's scale bar gives
//                           the length of a round number of pixels), one colour per view (the
//                           legend names them, or shows the colour strip when there are many);
//                           corners beyond the outlier threshold (core/calibrate/outliers.h) magenta.
//   residual_magnitude.png  RMS of |e| in cells of the imager (inliers only), colour bar in
//                           px; cells without corners grey ("no data" in the legend).
//   distortion.png          the distortion field: grey arrows q_d -> q_o on a 24 x 18 grid
//                           over the imager, q_o = K x, x = unproject(q_d) the ideal
//                           pin-hole point, drawn to the axes' scale (a reference arrow in the
//                           legend); and, as in Ricolfe-Viala 2013 Fig. 3, the
//                           corners of one view (the one spanning the largest area) detected
//                           blue, corrected red; the image outline; the CAI circle (radius
//                           cai_radius_px about the image centre) when the paper correction
//                           ran. Corrected points farther than one image size from the centre are left out.
//   uncertainty.png         the projection 1-sigma of rays (core/calibrate/uncertainty.h) as a heat
//                           map with a colour bar in px, the used corners and the valid-intrinsics
//                           region (when computed); where the lens has no projection grey ("no
//                           projection" in the legend).
// The canvases are kPlotWidth px wide (the imager, or for distortion.png the region holding
// the points, scaled to fit between the axes). Files are written atomically (core/io/atomic_file.h).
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

// The distortion length (px) of distortion.png's reference arrow when the plot draws
// `canvas_per_px` canvas px per image pixel: a round number drawn at most 150 px long.
double distortion_reference_px(double canvas_per_px);

}  // namespace decal
