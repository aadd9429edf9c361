#include "params/catalog.h"

#include "scene/samples.h"

namespace prime {

std::vector<ParamSpec> all_param_specs() {
  std::vector<ParamSpec> all;
  auto add = [&](std::vector<ParamSpec> group) {
    all.insert(all.end(), std::make_move_iterator(group.begin()), std::make_move_iterator(group.end()));
  };
  add(SampleSettings::param_specs());
  return all;
}

}  // namespace prime
