// A multilayer perceptron read from net.json ("offdyn-mlp/1", docs/surrogate.md):
// standardised inputs x~ = (x - mean) / scale, dense layers
// h = act(W h + b), outputs y = y~ * scale + mean. Evaluated with its exact
// Jacobian dy/dx (forward-mode chain rule through the layers) without
// allocation: the work vectors are fixed-capacity Eigen objects on the
// stack, so one network (part of an immutable Model) can be evaluated by
// several Systems at once. The capacities bound the network's size (kMax*).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace offdyn {

class Mlp {
 public:
  static constexpr int kMaxWidth = 128;  // neurons per layer, and outputs
  static constexpr int kMaxInputs = 16;
  enum class Activation { Tanh, Relu, Identity };
  struct Layer {
    Eigen::MatrixXd W;  // rows: the layer's outputs
    Eigen::VectorXd b;
    Activation act = Activation::Identity;
  };

  std::vector<std::string> inputs, outputs;
  Eigen::VectorXd input_mean, input_scale, output_mean, output_scale;
  Eigen::VectorXd input_min, input_max;  // training range; empty where net.json has none
  std::vector<Layer> layers;
  nlohmann::json training;  // free-form provenance

  int input_count() const { return int(inputs.size()); }
  int output_count() const { return int(outputs.size()); }
  // y = f(x) (y: output_count values); with J, also dy/dx row-major
  // (J[o * input_count() + i] = dy_o/dx_i). Does not allocate.
  void evaluate(const double* x, double* y, double* J = nullptr) const;

  // Reads and checks a network file: false with every problem in `errors`,
  // each as "/json/pointer: what is wrong (found X; expected Y)".
  static bool read(const std::filesystem::path& file, Mlp& out, std::vector<std::string>& errors);
  // The same from a parsed document.
  static bool from_json(const nlohmann::json& doc, Mlp& out, std::vector<std::string>& errors);
};

}  // namespace offdyn
