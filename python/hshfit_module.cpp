// The Python module `hshfit` (CONVENTIONS 8): fits from numpy arrays, models
// (predict, coefficients, covariance, report, save, export), model and
// measurement files, the reciprocity test and basis values.
//
// Arrays: inputs are taken as float64 (py::array_t with forcecast: no copy
// when already float64 and contiguous) and copied once into the library's
// Eigen vectors (DirectionPairs owns its storage); outputs are the library's
// Eigen results handed to numpy without a copy (the matrix is moved into a
// capsule that owns it). Long calls (fit, reciprocity, predict, export)
// release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "hshfit/report_json.h"
#include "hsh/basis.h"
#include "hsh/error.h"
#include "hsh/family.h"
#include "hshfit/fit.h"
#include "hshfit/importers.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_export.h"
#include "hshfit/model_file.h"
#include "hshfit/model_selection.h"
#include "hshfit/reciprocity.h"

namespace py = pybind11;

namespace hshfit::python {
namespace {

using InArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A numpy array owning `m` (moved, not copied); one channel -> shape [S].
py::array ToNumpy(Eigen::MatrixXd&& m, bool squeeze) {
  auto* owned = new Eigen::MatrixXd(std::move(m));
  py::capsule owner(owned, [](void* p) { delete static_cast<Eigen::MatrixXd*>(p); });
  const auto rows = static_cast<py::ssize_t>(owned->rows()), cols = static_cast<py::ssize_t>(owned->cols());
  const py::ssize_t d = sizeof(double);
  if (squeeze && cols == 1) return py::array_t<double>({rows}, {d}, owned->data(), owner);
  return py::array_t<double>({rows, cols}, {d, d * rows}, owned->data(), owner);  // column-major view
}

Eigen::VectorXd ToVector(const InArray& a, const char* name, py::ssize_t n = -1) {
  if (a.ndim() != 1) throw py::value_error(std::string(name) + " must be a 1-D array");
  if (n >= 0 && a.shape(0) != n)
    throw py::value_error(std::string(name) + " has " + std::to_string(a.shape(0)) + " entries, expected " +
                          std::to_string(n));
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

hsh::DirectionPairs Pairs(const InArray& ti, const InArray& pi, const InArray& to, const InArray& po) {
  hsh::DirectionPairs x;
  x.theta_i = ToVector(ti, "theta_i");
  const py::ssize_t n = x.theta_i.size();
  x.phi_i = ToVector(pi, "phi_i", n);
  x.theta_o = ToVector(to, "theta_o", n);
  x.phi_o = ToVector(po, "phi_o", n);
  return x;
}

// [S] or [S, C] (row-major numpy) -> S x C.
Eigen::MatrixXd ToMatrix(const InArray& a, py::ssize_t rows, const char* name) {
  if (a.ndim() == 1) return ToVector(a, name, rows);
  if (a.ndim() != 2 || a.shape(0) != rows)
    throw py::value_error(std::string(name) + " must have shape [S] or [S, C] with S = " + std::to_string(rows));
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(a.data(), a.shape(0), a.shape(1));
}

Measurements MakeMeasurements(const InArray& ti, const InArray& pi, const InArray& to, const InArray& po,
                              const InArray& values, const py::object& sigma, const py::object& channels,
                              const std::string& quantity) {
  Measurements m;
  m.x = Pairs(ti, pi, to, po);
  m.value = ToMatrix(values, m.x.size(), "values");
  if (!sigma.is_none()) m.sigma = ToMatrix(sigma.cast<InArray>(), m.x.size(), "sigma");
  if (!channels.is_none()) {
    m.channels = channels.cast<std::vector<std::string>>();
  } else {
    for (int c = 0; c < m.n_channels(); ++c) m.channels.push_back(m.n_channels() == 1 ? "value" : "c" + std::to_string(c));
  }
  m.quantity = QuantityFromString(quantity);
  m.source = "python arrays";
  m.Validate("arrays");
  return m;
}

py::object JsonToPython(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// A model and, when it was fitted here, the fit's report (`fit --json`).
struct PyModel {
  Model model;
  nlohmann::json report;
};

// f; (f, se) with return_se; (f, lo, hi) or (f, se, lo, hi) with a level
// (eval's <ch>_pred, _se, _lo, _hi).
py::object PyPredict(const PyModel& self, const InArray& ti, const InArray& pi, const InArray& to,
                    const InArray& po, bool return_se, const py::object& level) {
  const hsh::DirectionPairs x = Pairs(ti, pi, to, po);
  const bool interval = !level.is_none();
  const double L = interval ? level.cast<double>() : 0.0;
  if (interval && !(L > 0 && L < 1)) throw py::value_error("level must be in (0, 1), got " + std::to_string(L));
  if (interval) {
    if (const std::string why = PredictionIntervalUnavailable(self.model); !why.empty())
      throw py::value_error("no prediction interval: " + why);
  }
  Eigen::MatrixXd f, se, lo, hi;
  {
    py::gil_scoped_release release;
    if (interval) {
      PredictionInterval iv = PredictInterval(self.model, x, L);
      f = std::move(iv.prediction);
      se = std::move(iv.standard_error);
      lo = std::move(iv.lo);
      hi = std::move(iv.hi);
    } else {
      f = PredictBrdf(self.model, x);
      if (return_se) se = PredictionStandardError(self.model, x);
    }
  }
  if (!return_se && !interval) return ToNumpy(std::move(f), true);
  if (return_se && se.size() == 0) throw py::value_error("the model has no covariance (fitted with no_covariance=True?)");
  if (!interval) return py::make_tuple(ToNumpy(std::move(f), true), ToNumpy(std::move(se), true));
  if (!return_se) return py::make_tuple(ToNumpy(std::move(f), true), ToNumpy(std::move(lo), true), ToNumpy(std::move(hi), true));
  return py::make_tuple(ToNumpy(std::move(f), true), ToNumpy(std::move(se), true), ToNumpy(std::move(lo), true),
                        ToNumpy(std::move(hi), true));
}

PyModel PyFit(const InArray& ti, const InArray& pi, const InArray& to, const InArray& po, const InArray& values,
              const std::string& basis, int order, const std::string& solver, bool autoselect,
              const py::object& sigma, double lambda, const std::string& lambda_rule, const std::string& regulariser,
              const std::string& target, int folds, const std::string& fold_kind, std::uint64_t seed, bool no_sigma,
              bool no_checks, bool no_complement, bool no_covariance, bool validate, const py::object& channels,
              const std::string& quantity, const py::object& families, int max_order, int max_coefficients,
              bool no_prune) {
  const Measurements data = MakeMeasurements(ti, pi, to, po, values, sigma, channels, quantity);
  // The same options as `hshfit fit` (cmd_fit.cpp), named as its flags.
  FitOptions f;
  f.family = hsh::FamilyFromString(basis);
  f.order = order;
  f.target = TargetFromString(target);
  f.solver.solver = SolverFromString(solver);
  f.regulariser = RegulariserFromString(regulariser);
  f.lambda_rule = LambdaRuleFromString(lambda_rule);
  f.lambda = lambda;
  f.folds = folds;
  f.fold_kind = FoldKindFromString(fold_kind);
  f.seed = seed;
  f.use_sigma = !no_sigma;
  f.physical_checks = !no_checks;
  f.nonreciprocal_check = !no_complement;
  f.covariance = !no_covariance;
  f.validate = validate;
  if (const std::string why = f.Invalid(); !why.empty()) throw hsh::Error(why);
  AutoOptions a;
  if (!families.is_none())
    for (const auto& name : families.cast<std::vector<std::string>>()) a.families.push_back(hsh::FamilyFromString(name));
  a.max_order = max_order;
  a.max_coefficients = max_coefficients;
  a.seed = seed;
  a.use_sigma = !no_sigma;
  a.prune = !no_prune;
  a.check_stability = !no_checks;
  PyModel out;
  {
    py::gil_scoped_release release;
    AutoReport selection;
    if (autoselect) selection = SelectModel(data, a);
    // FitChosen: ChosenFitOptions(selection, f), reusing the selection's constrained work.
    FitReport r = autoselect ? FitChosen(data, selection, f) : Fit(data, f);
    r.model.strings["software_version"] = "hshfit " HSHFIT_VERSION " (python)";
    out.report = FitReportJson(r);
    if (autoselect) out.report["auto"] = AutoReportJson(selection);
    out.model = std::move(r.model);
  }
  return out;
}

}  // namespace
}  // namespace hshfit::python

PYBIND11_MODULE(hshfit, mod) {
  using namespace hshfit;
  using namespace hshfit::python;
  mod.doc() = "hshfit: reciprocal hemispherical-harmonic fits of BRDF measurements (CONVENTIONS 8)";
  mod.attr("__version__") = HSHFIT_VERSION;
  py::register_exception<hsh::Error>(mod, "Error", PyExc_ValueError);

  py::class_<PyModel>(mod, "Model", "A fitted BRDF model (hshfit.fit or hshfit.load_model)")
      .def_property_readonly("basis", [](const PyModel& m) { return hsh::ToString(m.model.family); })
      .def_property_readonly("order", [](const PyModel& m) { return m.model.order; })
      .def_property_readonly("target", [](const PyModel& m) { return ToString(m.model.target); })
      .def_property_readonly("channels", [](const PyModel& m) { return m.model.channels; })
      .def_property_readonly("index",
                             [](const PyModel& m) {
                               Eigen::MatrixXd idx(m.model.n_coefficients(), 4);
                               for (int j = 0; j < m.model.n_coefficients(); ++j) {
                                 const auto& b = m.model.index[j];
                                 idx.row(j) << b.n, b.m, b.p, b.q;
                               }
                               return ToNumpy(std::move(idx), false).attr("astype")("int32");
                             },
                             "(n, m, p, q) per coefficient, [K, 4]")
      .def_property_readonly("coefficients",
                             [](const PyModel& m) { return ToNumpy(Eigen::MatrixXd(m.model.coefficients), true); },
                             "[K] for one channel, else [K, C]")
      .def_property_readonly("covariance",
                             [](const PyModel& m) -> py::object {
                               if (m.model.covariance.size() == 0) return py::none();
                               return ToNumpy(Eigen::MatrixXd(m.model.covariance), false);
                             },
                             "unscaled coefficient covariance [K, K] (times sigma2[c] per channel), or None")
      .def_property_readonly("sigma2",
                             [](const PyModel& m) { return ToNumpy(Eigen::MatrixXd(m.model.sigma2), true); })
      .def_property_readonly("report",
                             [](const PyModel& m) -> py::object {
                               if (m.report.is_null()) return py::dict();
                               return JsonToPython(m.report);
                             },
                             "the JSON object of `hshfit fit --json` as a dict (empty for a loaded model)")
      .def("predict", &PyPredict, py::arg("theta_i"), py::arg("phi_i"), py::arg("theta_o"), py::arg("phi_o"),
           py::arg("return_se") = false, py::arg("level") = py::none(),
           "BRDF values ([S] for one channel, else [S, C]); with return_se=True also the standard error "
           "of the prediction (as `eval`'s <ch>_se); with level=L (in (0, 1), as `eval --level`) also the "
           "prediction interval lo, hi of a new measurement (as `eval`'s <ch>_lo, <ch>_hi): returns f, "
           "(f, se), (f, lo, hi) or (f, se, lo, hi)")
      .def("save", [](const PyModel& m, const std::string& path) { WriteModel(path, m.model); }, py::arg("path"))
      .def("export",
           [](const PyModel& m, const std::string& path, const std::string& format, int grid_theta, int grid_phi) {
             ExportOptions o;
             o.n_theta = grid_theta;
             o.n_phi = grid_phi;
             o.source = "python";
             ExportSummary s;
             {
               py::gil_scoped_release release;
               s = ExportModel(m.model, ExportFormatFromString(format), path, o);
             }
             py::dict d;
             d["format"] = s.format;
             d["output"] = s.output;
             d["n_values"] = s.n_values;
             if (s.format == "merl") {
               d["n_clamped"] = s.n_clamped;
               d["n_below_horizon"] = s.n_below_horizon;
             }
             return d;
           },
           py::arg("path"), py::arg("format"), py::arg("grid_theta") = ExportOptions{}.n_theta,
           py::arg("grid_phi") = ExportOptions{}.n_phi, "as `hshfit export` (merl, c, glsl, csv-grid)")
      .def("__repr__", [](const PyModel& m) {
        return "<hshfit.Model " + hsh::ToString(m.model.family) + " order " + std::to_string(m.model.order) + ", " +
               std::to_string(m.model.n_coefficients()) + " coefficients x " + std::to_string(m.model.n_channels()) +
               " channel(s)>";
      });

  mod.def("fit", &PyFit, py::arg("theta_i"), py::arg("phi_i"), py::arg("theta_o"), py::arg("phi_o"),
          py::arg("values"), py::kw_only(), py::arg("basis") = "isotropic-hsh", py::arg("order") = 4,
          py::arg("solver") = "qr", py::arg("auto") = false, py::arg("sigma") = py::none(), py::arg("lambda_") = 0.0,
          py::arg("lambda_rule") = "fixed", py::arg("regulariser") = "ridge", py::arg("target") = "brdf",
          py::arg("folds") = 5, py::arg("fold_kind") = "random", py::arg("seed") = 1, py::arg("no_sigma") = false,
          py::arg("no_checks") = false, py::arg("no_complement") = false, py::arg("no_covariance") = false,
          py::arg("validate") = false, py::arg("channels") = py::none(), py::arg("quantity") = "brdf",
          py::arg("families") = py::none(), py::arg("max_order") = 16, py::arg("max_coefficients") = 600,
          py::arg("no_prune") = false,
          "Fit a reciprocal basis to measurements given as arrays (radians; values [S] or [S, C]). Keyword "
          "names are `hshfit fit`'s flags with underscores (lambda_ for --lambda). Returns a Model.");

  mod.def("load_model", [](const std::string& path) { return PyModel{ReadModel(path), nullptr}; }, py::arg("path"));

  mod.def("load_measurements",
          [](const std::string& path, const std::string& format) {
            Measurements m = Import(path, InputFormatFromString(format));
            py::dict d;
            d["theta_i"] = ToNumpy(Eigen::MatrixXd(m.x.theta_i), true);
            d["phi_i"] = ToNumpy(Eigen::MatrixXd(m.x.phi_i), true);
            d["theta_o"] = ToNumpy(Eigen::MatrixXd(m.x.theta_o), true);
            d["phi_o"] = ToNumpy(Eigen::MatrixXd(m.x.phi_o), true);
            d["values"] = ToNumpy(std::move(m.value), true);
            d["sigma"] = m.sigma.size() ? py::object(ToNumpy(std::move(m.sigma), true)) : py::object(py::none());
            d["channels"] = m.channels;
            d["quantity"] = ToString(m.quantity);
            d["source"] = m.source;
            return d;
          },
          py::arg("path"), py::arg("format") = "auto",
          "A measurement file (HDF5, or CSV / PTFE / ALTA / MERL) as a dict of arrays");

  mod.def("reciprocity",
          [](const InArray& ti, const InArray& pi, const InArray& to, const InArray& po, const InArray& values,
             const std::string& basis, int order, const std::string& target, const py::object& sigma) {
            const Measurements data = MakeMeasurements(ti, pi, to, po, values, sigma, py::none(), "brdf");
            ReciprocityOptions o;
            o.family = hsh::FamilyFromString(basis);
            o.order = order;
            o.target = TargetFromString(target);
            if (const std::string why = o.Invalid(); !why.empty()) throw hsh::Error(why);
            ReciprocityReport r;
            {
              py::gil_scoped_release release;
              r = MeasureReciprocity(data, o);
            }
            py::dict d;
            d["violation_l2"] = r.model.violation_l2;
            d["f_statistic"] = r.model.f_statistic;
            d["p_value"] = r.model.p_value;
            d["n_pairs"] = r.pairs.n_pairs;
            d["pair_rel_diff_median"] = r.pairs.median;
            d["pair_rel_diff_p95"] = r.pairs.p95;
            d["n_samples"] = r.n_samples;
            return d;
          },
          py::arg("theta_i"), py::arg("phi_i"), py::arg("theta_o"), py::arg("phi_o"), py::arg("values"),
          py::kw_only(), py::arg("basis") = "isotropic-hsh", py::arg("order") = 6, py::arg("target") = "brdf-coscos",
          py::arg("sigma") = py::none(), "The reciprocity test of `hshfit reciprocity` (CONVENTIONS 5 keys)");

  mod.def("basis",
          [](const InArray& ti, const InArray& pi, const InArray& to, const InArray& po, const std::string& basis,
             int order, const std::string& part) {
            const hsh::DirectionPairs x = Pairs(ti, pi, to, po);
            const auto b = hsh::MakeBasis(hsh::FamilyFromString(basis), order, hsh::PartFromString(part));
            Eigen::MatrixXd values;
            {
              py::gil_scoped_release release;
              values = b->Evaluate(x);
            }
            std::vector<std::string> names;
            for (const auto& i : b->index())
              names.push_back(std::to_string(i.n) + ":" + std::to_string(i.m) + ":" + std::to_string(i.p) + ":" +
                              std::to_string(i.q));
            return py::make_tuple(ToNumpy(std::move(values), false), names);
          },
          py::arg("theta_i"), py::arg("phi_i"), py::arg("theta_o"), py::arg("phi_o"), py::kw_only(),
          py::arg("basis") = "isotropic-hsh", py::arg("order") = 2, py::arg("part") = "reciprocal",
          "Values of a basis family at direction pairs: ([S, K] array, names n:m:p:q), as `hshfit basis`");
}
