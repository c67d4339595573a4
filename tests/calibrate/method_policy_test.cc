// The method policy table against the registry: every registered model has a policy and is
// usable by some method in the domain that method fits in; every method's default and --model
// auto candidates are models the method allows.
#include <catch2/catch.hpp>

#include "core/calibrate/method_policy.h"
#include "core/camera/registry.h"
#include "core/error.h"

using namespace decal;

TEST_CASE("every registered model has a method policy that some method allows", "[calibrate]") {
  for (const auto& info : model_registry()) {
    INFO("model " << info.name);
    const MethodPolicy& p = method_policy(info.name);
    CHECK_FALSE(p.methods.empty());
    const auto model = info.make();
    for (int k : p.correction_gauge) CHECK((k >= 0 && k < static_cast<int>(model->params().size())));
    CHECK(p.linear_guess_params <= static_cast<int>(model->params().size()));
    // a fisheye start on rays is for models that see past 90 degrees
    if (p.equidistant_start) CHECK(model->sees_past_90());
  }
  CHECK_THROWS_AS(method_policy("no-such-model"), InputError);
}

TEST_CASE("the methods' defaults and the auto candidates are allowed models", "[calibrate]") {
  for (Method m : {Method::Decoupled, Method::Zhang}) {
    INFO("method " << to_string(m));
    CHECK(model_allows(default_model(m), m));
    CHECK(method_from_string(to_string(m)) == m);
  }
  for (const auto& [method, model] : auto_candidates()) CHECK(model_allows(model, method));
  CHECK(model_names_for(Method::Decoupled) == std::vector<std::string>{"division", "rational", "poly-r2", "poly-r2-r4", "poly-r-r2"});
}
