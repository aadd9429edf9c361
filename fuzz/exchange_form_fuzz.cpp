// read_predictions: the exchange form `prime eval --import` reads (JSON lines of
// {scene, target, t0, trajectories, probabilities}); its documented error is a
// std::runtime_error naming the file and line.
// Seeds: the regression folder holds a few lines as `prime eval --export` writes them.
#include "fuzz/fuzz_support.h"
#include "pipeline/exchange_form.h"

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = prime::fuzz::write_scratch("predictions_fuzz.jsonl", prime::fuzz::bytes(data, size));
  try {
    (void)prime::pipeline::read_predictions(path);
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind(path, 0) != 0) {
      std::fprintf(stderr, "the error does not name the file: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
