#include "modules/surrogate/mlp.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace offdyn {

namespace {

using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, Mlp::kMaxWidth, 1>;
using Jac = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, Mlp::kMaxWidth, Mlp::kMaxInputs>;

std::string dump(const nlohmann::json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

struct Checker {
  std::vector<std::string>& errors;
  void error(const std::string& ptr, const std::string& what, const std::string& found = {},
             const std::string& expected = {}) {
    std::string m = (ptr.empty() ? "/" : ptr) + ": " + what;
    if (!found.empty() || !expected.empty()) {
      m += " (";
      if (!found.empty()) m += "found " + found;
      if (!found.empty() && !expected.empty()) m += "; ";
      if (!expected.empty()) m += "expected " + expected;
      m += ")";
    }
    errors.push_back(m);
  }
  // An array of unique, non-empty names.
  bool names(const nlohmann::json& doc, const char* key, std::size_t max, std::vector<std::string>& out) {
    const std::string ptr = std::string("/") + key;
    if (!doc.contains(key)) return error(ptr, "missing", "", "an array of names"), false;
    const auto& v = doc[key];
    if (!v.is_array() || v.empty() || v.size() > max)
      return error(ptr, "not a usable list of names", dump(v),
                   "an array of 1 to " + std::to_string(max) + " strings"), false;
    bool ok = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string p = ptr + "/" + std::to_string(i);
      if (!v[i].is_string() || v[i].get<std::string>().empty()) {
        error(p, "a name must be a non-empty string", dump(v[i]), "\"name\""), ok = false;
        continue;
      }
      const std::string n = v[i].get<std::string>();
      for (const auto& o : out)
        if (o == n) error(p, "the name is given twice", dump(v[i]), "unique names"), ok = false;
      out.push_back(n);
    }
    return ok;
  }
  // An array of n finite numbers (positive where `positive`).
  bool vector(const nlohmann::json& v, const std::string& ptr, std::size_t n, bool positive, Eigen::VectorXd& out) {
    if (!v.is_array() || v.size() != n)
      return error(ptr, "wrong length or not an array", dump(v), "an array of " + std::to_string(n) + " numbers"),
             false;
    out.resize(Eigen::Index(n));
    bool ok = true;
    for (std::size_t i = 0; i < n; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>()) || (positive && !(v[i].get<double>() > 0))) {
        error(ptr + "/" + std::to_string(i), positive ? "a scale must be a finite number > 0" : "not a finite number",
              dump(v[i]), positive ? "a number > 0" : "a number");
        ok = false;
        continue;
      }
      out[Eigen::Index(i)] = v[i].get<double>();
    }
    return ok;
  }
  bool member(const nlohmann::json& doc, const char* key, std::size_t n, bool positive, Eigen::VectorXd& out) {
    if (!doc.contains(key))
      return error(std::string("/") + key, "missing", "", "an array of " + std::to_string(n) + " numbers"), false;
    return vector(doc[key], std::string("/") + key, n, positive, out);
  }
};

}  // namespace

bool Mlp::from_json(const nlohmann::json& doc, Mlp& m, std::vector<std::string>& errors) {
  Checker c{errors};
  const std::size_t before = errors.size();
  if (!doc.is_object()) return c.error("", "a network file holds one JSON object", dump(doc), "{\"format\": ...}"), false;
  static const char* kKeys[] = {"format",      "inputs",       "outputs",   "input_mean", "input_scale",
                                "output_mean", "output_scale", "input_min", "input_max",  "layers", "training"};
  for (const auto& [k, v] : doc.items()) {
    bool known = false;
    for (const char* key : kKeys) known = known || k == key;
    if (!known) c.error("/" + k, "unknown key", "\"" + k + "\"", "one of format, inputs, outputs, input_mean, "
                        "input_scale, output_mean, output_scale, input_min, input_max, layers, training");
  }
  if (!doc.contains("format") || doc["format"] != "offdyn-mlp/1")
    c.error("/format", "not an offdyn network file", doc.contains("format") ? dump(doc["format"]) : "nothing",
            "\"offdyn-mlp/1\"");
  m = Mlp();
  const bool names_ok = c.names(doc, "inputs", kMaxInputs, m.inputs) & c.names(doc, "outputs", kMaxWidth, m.outputs);
  if (!names_ok) return false;
  const std::size_t ni = m.inputs.size(), no = m.outputs.size();
  c.member(doc, "input_mean", ni, false, m.input_mean);
  c.member(doc, "input_scale", ni, true, m.input_scale);
  c.member(doc, "output_mean", no, false, m.output_mean);
  c.member(doc, "output_scale", no, true, m.output_scale);
  if (doc.contains("input_min") != doc.contains("input_max")) {
    c.error(doc.contains("input_min") ? "/input_max" : "/input_min", "the training range needs both ends", "",
            "input_min and input_max, or neither");
  } else if (doc.contains("input_min") && c.member(doc, "input_min", ni, false, m.input_min) &&
             c.member(doc, "input_max", ni, false, m.input_max)) {
    for (std::size_t i = 0; i < ni; ++i)
      if (!(m.input_min[Eigen::Index(i)] < m.input_max[Eigen::Index(i)]))
        c.error("/input_max/" + std::to_string(i), "the training range of '" + m.inputs[i] + "' is empty",
                dump(doc["input_max"][i]), "> input_min " + dump(doc["input_min"][i]));
  }
  if (doc.contains("training") && !doc["training"].is_object())
    c.error("/training", "the provenance is an object", dump(doc["training"]), "{\"samples\": ..., ...}");
  else if (doc.contains("training"))
    m.training = doc["training"];
  if (!doc.contains("layers") || !doc["layers"].is_array() || doc["layers"].empty()) {
    c.error("/layers", "a network needs at least one layer", doc.contains("layers") ? dump(doc["layers"]) : "nothing",
            "[{\"weights\": [[...]], \"bias\": [...], \"activation\": ...}, ...]");
    return false;
  }
  std::size_t width = ni;  // inputs of the next layer
  const auto& layers = doc["layers"];
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const std::string p = "/layers/" + std::to_string(l);
    const auto& L = layers[l];
    if (!L.is_object()) {
      c.error(p, "a layer is an object", dump(L), "{\"weights\", \"bias\", \"activation\"}");
      return false;
    }
    for (const auto& [k, v] : L.items())
      if (k != "weights" && k != "bias" && k != "activation")
        c.error(p + "/" + k, "unknown key", "\"" + k + "\"", "weights, bias, activation");
    Layer layer;
    const std::string act = L.contains("activation") && L["activation"].is_string() ? L["activation"].get<std::string>() : "";
    if (act == "tanh") layer.act = Activation::Tanh;
    else if (act == "relu") layer.act = Activation::Relu;
    else if (act == "identity") layer.act = Activation::Identity;
    else c.error(p + "/activation", "unknown activation", L.contains("activation") ? dump(L["activation"]) : "nothing",
                 "\"tanh\", \"relu\" or \"identity\"");
    const auto* W = L.contains("weights") ? &L["weights"] : nullptr;
    if (!W || !W->is_array() || W->empty() || W->size() > std::size_t(kMaxWidth)) {
      c.error(p + "/weights", "the weights are 1 to " + std::to_string(kMaxWidth) + " rows (one per output of the layer)",
              W ? dump(*W) : "nothing", "[[w11, w12, ...], ...]");
      return false;
    }
    const std::size_t rows = W->size();
    layer.W.resize(Eigen::Index(rows), Eigen::Index(width));
    bool ok = true;
    for (std::size_t i = 0; i < rows && ok; ++i) {
      const std::string pr = p + "/weights/" + std::to_string(i);
      if (!(*W)[i].is_array() || (*W)[i].size() != width) {
        c.error(pr, "a row of weights has one entry per input of the layer (" +
                        (l == 0 ? std::string("the network's inputs") : "the rows of layer " + std::to_string(l - 1)) + ")",
                (*W)[i].is_array() ? std::to_string((*W)[i].size()) + " entries" : dump((*W)[i]),
                std::to_string(width) + " numbers");
        ok = false;
        break;
      }
      for (std::size_t j = 0; j < width; ++j) {
        const auto& v = (*W)[i][j];
        if (!v.is_number() || !std::isfinite(v.get<double>())) {
          c.error(pr + "/" + std::to_string(j), "not a finite number", dump(v), "a number");
          ok = false;
          break;
        }
        layer.W(Eigen::Index(i), Eigen::Index(j)) = v.get<double>();
      }
    }
    if (!ok) return false;
    if (!L.contains("bias")) c.error(p + "/bias", "missing", "", "an array of " + std::to_string(rows) + " numbers");
    else c.vector(L["bias"], p + "/bias", rows, false, layer.b);
    m.layers.push_back(std::move(layer));
    width = rows;
  }
  if (width != no)
    c.error("/layers/" + std::to_string(layers.size() - 1) + "/weights",
            "the last layer has one row per output of the network", std::to_string(width) + " rows",
            std::to_string(no) + " (the length of /outputs)");
  return errors.size() == before;
}

bool Mlp::read(const std::filesystem::path& file, Mlp& out, std::vector<std::string>& errors) {
  std::ifstream in(file);
  if (!in) {
    errors.push_back("/: cannot read the file");
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    errors.push_back(std::string("/: not valid JSON: ") + e.what());
    return false;
  }
  return from_json(doc, out, errors);
}

void Mlp::evaluate(const double* x, double* y, double* J) const {
  const int ni = input_count();
  const Eigen::Map<const Eigen::VectorXd> xin(x, ni);
  Vec h = (xin - input_mean).cwiseQuotient(input_scale), z;
  Jac D, Dn;  // d h / d x
  if (J) D = input_scale.cwiseInverse().asDiagonal();
  for (const Layer& L : layers) {
    z.noalias() = L.W * h;
    z += L.b;
    if (J) {
      Dn.resize(L.W.rows(), ni);
      for (int k = 0; k < ni; ++k) Dn.col(k).noalias() = L.W * D.col(k);
    }
    switch (L.act) {
      case Activation::Tanh:
        h = z.array().tanh();
        if (J) Dn = (1.0 - h.array().square()).matrix().asDiagonal() * Dn;
        break;
      case Activation::Relu:
        h = z.cwiseMax(0.0);
        if (J) Dn = (z.array() > 0).cast<double>().matrix().asDiagonal() * Dn;  // the kink at 0: slope 0
        break;
      case Activation::Identity:
        h = z;
        break;
    }
    if (J) D = Dn;
  }
  Eigen::Map<Eigen::VectorXd>(y, output_count()) = h.cwiseProduct(output_scale) + output_mean;
  if (J)
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(J, output_count(), ni) =
        output_scale.asDiagonal() * D;
}

}  // namespace offdyn
