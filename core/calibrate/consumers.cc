#include "core/calibrate/consumers.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"

namespace decal {

namespace {
constexpr Consumer kConsumers[] = {Consumer::OpenCV, Consumer::OpenCVFisheye, Consumer::Ros, Consumer::Mrcal};
}

const char* consumer_name(Consumer consumer) {
  switch (consumer) {
    case Consumer::OpenCV: return "opencv";
    case Consumer::OpenCVFisheye: return "opencv-fisheye";
    case Consumer::Ros: return "ros";
    case Consumer::Mrcal: return "mrcal";
  }
  return "";
}

std::vector<Consumer> parse_consumers(const std::vector<std::string>& values) {
  std::vector<Consumer> out;
  for (const std::string& value : values) {
    std::istringstream in(value);
    std::string word;
    bool any = false;
    while (std::getline(in, word, ',')) {
      any = true;
      const auto* c = std::find_if(std::begin(kConsumers), std::end(kConsumers),
                                   [&](Consumer k) { return word == consumer_name(k); });
      if (c == std::end(kConsumers))
        throw InputError("--for: '" + word + "' is not one of opencv, opencv-fisheye, ros, mrcal");
      if (std::find(out.begin(), out.end(), *c) == out.end()) out.push_back(*c);
    }
    if (!any || value.back() == ',') throw InputError("--for: '" + value + "' is not a list of consumers (opencv, opencv-fisheye, ros, mrcal)");
  }
  return out;
}

const std::vector<std::string>& models_loaded_exactly(Consumer consumer) {
  static const std::vector<std::string> opencv = {"opencv8", "poly-r2", "poly-r2-r4"};
  static const std::vector<std::string> fisheye = {"kannala-brandt"};
  static const std::vector<std::string> ros = {"opencv8", "poly-r2", "poly-r2-r4", "kannala-brandt"};
  switch (consumer) {
    case Consumer::OpenCV: return opencv;
    case Consumer::OpenCVFisheye: return fisheye;
    case Consumer::Ros: return ros;
    case Consumer::Mrcal: return opencv;  // LENSMODEL_OPENCV8
  }
  return opencv;
}

std::vector<std::string> models_loaded_by_all(const std::vector<Consumer>& consumers) {
  if (consumers.empty()) return {};
  std::vector<std::string> out;
  for (const std::string& m : models_loaded_exactly(consumers.front())) {
    bool all = true;
    for (Consumer c : consumers) {
      const auto& held = models_loaded_exactly(c);
      all = all && std::find(held.begin(), held.end(), m) != held.end();
    }
    if (all) out.push_back(m);
  }
  return out;
}

std::string consumers_text(const std::vector<Consumer>& consumers) {
  std::string s;
  for (Consumer c : consumers) s += (s.empty() ? "" : ",") + std::string(consumer_name(c));
  return s;
}

}  // namespace decal
