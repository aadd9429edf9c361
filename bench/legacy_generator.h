#pragma once
// PRIME's generator before issue 14 (commit 9f89100), kept callable for the bench's ratio.
#include "generator/candidates.h"

namespace prime::legacy {

CandidateSet legacy_generate_candidates(const Scene& scene, const PredictionSample& sample, const GeneratorSettings& settings);

}  // namespace prime::legacy
