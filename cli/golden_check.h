#pragma once
// `render ... --check-against DIR`: a smoke check of a finished run. Every
// frame is compared with the golden frame of the same name in DIR: the PNGs
// by mean CIEDE2000, the EXRs (where both exist) by relative MSE, with the
// metrics of pipeline/metrics.h that `compare` uses. A frame past a threshold
// gets a difference image (<stem>_diff.png, |frame - golden| x 8) and a heat
// map (<stem>_heat.png, CIEDE2000 in false colour, 0..10) beside it, and the
// summary names the worst frames. --update-goldens writes the run's frames
// into DIR instead, accepting them as golden.
#include <optional>
#include <string>
#include <vector>

namespace vpl::cli {

struct GoldenCheck {
    std::string folder;               // "" = no check
    std::optional<double> maxRelMse;  // per frame, EXRs; default kDefaultMaxRelMse
    std::optional<double> maxDe00;    // per frame mean CIEDE2000, PNGs; default kDefaultMaxDe00
    bool update = false;              // --update-goldens
};

// Defaults, from configs/ci-smoke.yaml on llvmpipe: a re-render (egl or
// osmesa) is identical, 0 and 0; indirect_clamp 0.02 -> 0.05 gives a worst
// frame of dE00 0.0047 and rel. MSE 4.4e-5, -> 0.2 dE00 0.31 and 1.3e-3;
// +0.05 EV of exposure dE00 0.84 (EXRs, before exposure, unchanged).
inline constexpr double kDefaultMaxDe00 = 0.05;
inline constexpr double kDefaultMaxRelMse = 1e-5;

// Checks (or, with update, writes) the frames `stems` of outFolder (each
// <stem>.png, and <stem>.exr where exr). Returns true when every frame
// passes; prints the summary. runRender refuses a goldens folder that is not
// there before it renders; here a golden that is missing fails its frame.
// Throws RuntimeFailure when a file cannot be written.
bool checkAgainstGoldens(const std::string& outFolder, const std::vector<std::string>& stems, bool exr,
                         const GoldenCheck& check);

}  // namespace vpl::cli
