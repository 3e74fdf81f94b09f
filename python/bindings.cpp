// The Python module's native part, strata._strata: materials and the
// vectorised calls over numpy arrays. python/strata/__init__.py wraps it
// (argument forms, broadcasting, docstrings); docs/python.md documents both.
//
// Every call copies its inputs out of numpy, releases the GIL, and runs in
// parallel with oneTBB; row i's random numbers come from a seed fixed by the
// call's seed and i alone, so results do not depend on the number of threads
// and match the CLI's batch modes bit for bit.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "strata/bsdf.h"
#include "strata/estimators.h"
#include "strata/material_io.h"
#include "strata/preview/lobe.h"
#include "strata/preview/slice.h"
#include "strata/vector.h"

namespace py = pybind11;

namespace strata::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// The seed of row i of a call with `seed`: the rule of `strata eval --stdin`.
std::uint64_t row_seed(std::uint64_t seed, std::uint64_t i) { return seed * 0x9e3779b97f4a7c15ULL + i; }

/// A loaded material: its description, its stack, and what is built on
/// first use (the renderer-facing BSDF with its pdf fit, auto's choice).
class Material {
public:
    explicit Material(StackDesc desc) : stack_(desc) {}

    const Stack& stack() const { return stack_; }
    const LayeredBSDF& bsdf() const {
        std::call_once(bsdf_once_, [&] { bsdf_.emplace(stack_); });
        return *bsdf_;
    }
    /// The estimator for `name`: "auto" chooses by choose_method, once.
    Method method(const std::string& name) const {
        if (name == "auto") {
            std::call_once(auto_once_, [&] { auto_ = choose_method(stack_).method; });
            return auto_;
        }
        if (const auto m = parse_method(name)) return *m;
        throw py::value_error("method: expected \"auto\", \"uni\", \"bdpt\" or \"bdpt-naive\", got \"" + name + "\"");
    }

private:
    Stack stack_;
    mutable std::once_flag bsdf_once_, auto_once_;
    mutable std::optional<LayeredBSDF> bsdf_;
    mutable Method auto_ = Method::Uni;
};

std::shared_ptr<Material> make_material(StackDesc desc) {
    try {
        return std::make_shared<Material>(std::move(desc));
    } catch (const std::invalid_argument& e) {
        throw MaterialError(e.what());  // parse_material validates first; this is a backstop
    }
}

/// Directions read in place from an (N, 3) C-contiguous array of doubles
/// (the caller's argument keeps it alive); any other shape is a ValueError
/// naming the argument.
class Directions {
public:
    Directions(const Array& a, const char* name) {
        if (a.ndim() != 2 || a.shape(1) != 3) {
            std::string shape;
            for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
            throw py::value_error(std::string(name) + ": expected an array of shape (N, 3), got shape (" + shape + ")");
        }
        data_ = a.data();
        size_ = std::size_t(a.shape(0));
    }
    std::size_t size() const { return size_; }
    Vec3 operator[](std::size_t i) const { return {data_[3 * i], data_[3 * i + 1], data_[3 * i + 2]}; }

private:
    const double* data_ = nullptr;
    std::size_t size_ = 0;
};

void check_rows(const Directions& a, const Directions& b, const char* names) {
    if (a.size() != b.size())
        throw py::value_error(std::string(names) + ": expected the same number of rows, got " +
                              std::to_string(a.size()) + " and " + std::to_string(b.size()));
}

std::uint64_t count_arg(std::int64_t n, const char* name) {
    if (n <= 0 || n > (std::int64_t(1) << 40))
        throw py::value_error(std::string(name) + ": expected a count in [1, 2^40], got " + std::to_string(n));
    return std::uint64_t(n);
}

Array spectra(std::size_t n) { return Array({py::ssize_t(n), py::ssize_t(3)}); }
void put(Array& a, std::size_t i, const Spectrum& s) {
    auto w = a.mutable_unchecked<2>();
    for (py::ssize_t c = 0; c < 3; ++c) w(py::ssize_t(i), c) = s[std::size_t(c) % kChannels];
}
void put(Array& a, std::size_t i, const Vec3& v) {
    auto w = a.mutable_unchecked<2>();
    w(py::ssize_t(i), 0) = v.x;
    w(py::ssize_t(i), 1) = v.y;
    w(py::ssize_t(i), 2) = v.z;
}
std::vector<double> rgb_list(const Spectrum& s) { return {s[0], s[1 % kChannels], s[2 % kChannels]}; }

py::tuple eval(const Material& m, const Array& wi_a, const Array& wo_a, std::int64_t samples,
               const std::string& method, std::uint64_t seed) {
    const Directions wi(wi_a, "wi"), wo(wo_a, "wo");
    check_rows(wi, wo, "wi, wo");
    RunOptions opt;
    opt.samples = count_arg(samples, "samples");
    std::vector<Estimate> est(wi.size());
    {
        py::gil_scoped_release release;
        opt.method = m.method(method);
        tbb::parallel_for(std::size_t(0), wi.size(), [&](std::size_t i) {
            RunOptions o = opt;
            o.seed = row_seed(seed, i);
            est[i] = estimate_eval(m.stack(), wi[i], wo[i], o);
        });
    }
    Array value = spectra(wi.size()), err = spectra(wi.size());
    for (std::size_t i = 0; i < est.size(); ++i) {
        put(value, i, est[i].mean);
        put(err, i, est[i].stderr_);
    }
    return py::make_tuple(value, err, std::string(method_name(opt.method)));
}

py::dict albedo(const Material& m, const Array& w_a, std::int64_t samples, std::uint64_t seed) {
    const Directions w(w_a, "w");
    RunOptions opt;
    opt.samples = count_arg(samples, "samples");
    std::vector<AlbedoEstimate> est(w.size());
    {
        py::gil_scoped_release release;
        tbb::parallel_for(std::size_t(0), w.size(), [&](std::size_t i) {
            RunOptions o = opt;
            o.seed = row_seed(seed, i);
            est[i] = estimate_albedo(m.stack(), w[i], o);
        });
    }
    py::dict d;
    const auto column = [&](const char* key, auto part) {
        Array a = spectra(w.size());
        for (std::size_t i = 0; i < est.size(); ++i) put(a, i, part(est[i]));
        d[key] = a;
    };
    column("R", [](const AlbedoEstimate& e) { return e.R.mean; });
    column("T", [](const AlbedoEstimate& e) { return e.T.mean; });
    column("R_stderr", [](const AlbedoEstimate& e) { return e.R.stderr_; });
    column("T_stderr", [](const AlbedoEstimate& e) { return e.T.stderr_; });
    column("R_delta", [](const AlbedoEstimate& e) { return e.R_delta.mean; });
    column("T_delta", [](const AlbedoEstimate& e) { return e.T_delta.mean; });
    return d;
}

// Walks in fixed chunks with their own streams, as `strata sample` draws
// them: walk i uses stream i / 4096 of the seed, in order within its chunk.
constexpr std::size_t kSampleChunk = 4096;

py::dict sample(const Material& m, const Array& wo_a, std::uint64_t seed) {
    const Directions wo(wo_a, "wo");
    const std::size_t n = wo.size();
    std::vector<std::optional<BSDFSample>> out(n);
    {
        py::gil_scoped_release release;
        const LayeredBSDF& bsdf = m.bsdf();
        const std::size_t chunks = (n + kSampleChunk - 1) / kSampleChunk;
        tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
            Rng rng(seed, c);
            for (std::size_t i = c * kSampleChunk; i < std::min(n, (c + 1) * kSampleChunk); ++i)
                out[i] = bsdf.sample(wo[i], rng);
        });
    }
    Array wi({py::ssize_t(n), py::ssize_t(3)}), weight = spectra(n), pdf({py::ssize_t(n)});
    py::array_t<bool> delta({py::ssize_t(n)}), valid({py::ssize_t(n)});
    auto pw = pdf.mutable_unchecked<1>();
    auto dw = delta.mutable_unchecked<1>();
    auto vw = valid.mutable_unchecked<1>();
    for (std::size_t i = 0; i < n; ++i) {
        const auto& s = out[i];
        const auto k = py::ssize_t(i);
        put(wi, i, s ? s->wi : Vec3(0, 0, 0));
        put(weight, i, s ? s->weight : Spectrum(0.0));
        pw(k) = s ? s->pdf : 0.0;
        dw(k) = s && s->delta;
        vw(k) = s.has_value();
    }
    py::dict d;
    d["wi"] = wi;
    d["weight"] = weight;
    d["pdf"] = pdf;
    d["delta"] = delta;
    d["valid"] = valid;
    return d;
}

Array pdf(const Material& m, const Array& wo_a, const Array& wi_a) {
    const Directions wo(wo_a, "wo"), wi(wi_a, "wi");
    check_rows(wo, wi, "wo, wi");
    Array out({py::ssize_t(wo.size())});
    double* p = out.mutable_data();
    {
        py::gil_scoped_release release;
        const LayeredBSDF& bsdf = m.bsdf();
        tbb::parallel_for(std::size_t(0), wo.size(), [&](std::size_t i) { p[i] = bsdf.pdf(wo[i], wi[i]); });
    }
    return out;
}

Array delta_probability(const Material& m, const Array& wo_a) {
    const Directions wo(wo_a, "wo");
    Array out({py::ssize_t(wo.size())});
    double* p = out.mutable_data();
    {
        py::gil_scoped_release release;
        const LayeredBSDF& bsdf = m.bsdf();
        tbb::parallel_for(std::size_t(0), wo.size(), [&](std::size_t i) { p[i] = bsdf.delta_probability(wo[i]); });
    }
    return out;
}

py::dict lobe(const Material& m, const Array& wi_a, int resolution, std::int64_t spp, const std::string& method,
              std::uint64_t seed) {
    const Directions wi(wi_a, "wi");
    if (wi.size() != 1) throw py::value_error("wi: expected one direction");
    if (resolution < 8 || resolution > 2048) throw py::value_error("resolution: expected a disk diameter in [8, 2048]");
    preview::LobeSettings s;
    s.wi = wi[0];
    s.resolution = resolution;
    s.spp = int(std::min<std::uint64_t>(count_arg(spp, "spp"), 1u << 24));
    s.seed = seed;
    preview::LobeData d;
    {
        py::gil_scoped_release release;
        s.method = m.method(method);
        d = preview::compute_lobe(m.stack(), s);
    }
    const auto r = py::ssize_t(resolution);
    Array value({py::ssize_t(2), r, r}), err({py::ssize_t(2), r, r}), rgb({py::ssize_t(2), r, r, py::ssize_t(3)});
    auto vw = value.mutable_unchecked<3>();
    auto ew = err.mutable_unchecked<3>();
    auto cw = rgb.mutable_unchecked<4>();
    for (py::ssize_t h = 0; h < 2; ++h)
        for (py::ssize_t y = 0; y < r; ++y)
            for (py::ssize_t x = 0; x < r; ++x) {
                const std::size_t i = std::size_t(y * r + x);
                vw(h, y, x) = d.value[h][i];
                ew(h, y, x) = d.stderr_[h][i];
                for (py::ssize_t c = 0; c < 3; ++c) cw(h, y, x, c) = d.rgb[h][i][std::size_t(c) % kChannels];
            }
    py::dict out;
    out["value"] = value;
    out["stderr"] = err;
    out["rgb"] = rgb;
    out["max"] = d.max_value;
    out["method"] = std::string(method_name(s.method));
    out["delta_reflection"] = rgb_list(d.delta_reflection);
    out["delta_transmission"] = rgb_list(d.delta_transmission);
    return out;
}

py::dict slice(const Material& m, double theta_i, double plane, double step, std::int64_t samples,
               const std::vector<std::string>& methods, std::uint64_t seed) {
    if (!(theta_i >= 0 && theta_i <= 180)) throw py::value_error("theta_i: expected degrees in [0, 180]");
    if (!(plane >= -360 && plane <= 360)) throw py::value_error("plane: expected degrees in [-360, 360]");
    if (!(step >= 0.05 && step <= 45)) throw py::value_error("step: expected degrees in [0.05, 45]");
    if (methods.empty()) throw py::value_error("methods: expected at least one method");
    preview::SliceSettings s;
    s.theta_i = theta_i;
    s.plane = plane;
    s.step = step;
    s.samples = count_arg(samples, "samples");
    s.seed = seed;
    std::vector<preview::SlicePoint> points;
    {
        py::gil_scoped_release release;
        s.methods.clear();
        for (const auto& name : methods) s.methods.push_back(m.method(name));
        points = preview::compute_slice(m.stack(), s);
    }
    const preview::SliceDeltaLobes delta = preview::slice_delta_lobes(m.stack(), theta_i, seed);
    const std::size_t n = points.size();
    Array theta({py::ssize_t(n)}), value = spectra(n), err = spectra(n);
    py::array_t<bool> trans({py::ssize_t(n)});
    py::list names;
    auto tw = theta.mutable_unchecked<1>();
    auto sw = trans.mutable_unchecked<1>();
    for (std::size_t i = 0; i < n; ++i) {
        tw(py::ssize_t(i)) = points[i].theta_o;
        sw(py::ssize_t(i)) = points[i].transmission;
        put(value, i, points[i].value);
        put(err, i, points[i].stderr_);
        names.append(std::string(method_name(points[i].method)));
    }
    py::dict out;
    out["method"] = names;
    out["transmission"] = trans;
    out["theta_o"] = theta;
    out["value"] = value;
    out["stderr"] = err;
    out["delta_reflection"] = rgb_list(delta.reflection);
    out["delta_transmission"] = rgb_list(delta.transmission);
    out["delta_theta"] = py::make_tuple(delta.theta_reflection, delta.theta_transmission);
    return out;
}

Array directions_from_degrees(const Array& theta_a, const Array& phi_a) {
    if (theta_a.ndim() != 1 || phi_a.ndim() != 1 || theta_a.shape(0) != phi_a.shape(0))
        throw py::value_error("theta, phi: expected 1-d arrays of one length");
    const auto t = theta_a.unchecked<1>();
    const auto p = phi_a.unchecked<1>();
    Array out({theta_a.shape(0), py::ssize_t(3)});
    for (py::ssize_t i = 0; i < theta_a.shape(0); ++i) put(out, std::size_t(i), direction_from_degrees(t(i), p(i)));
    return out;
}

}  // namespace
}  // namespace strata::python

PYBIND11_MODULE(_strata, m) {
    using namespace strata;
    using namespace strata::python;
    m.doc() = "strata's native calls; use the strata package, which wraps them (help(strata)).";
    // A ValueError, so that callers catching bad input catch it too.
    py::register_exception<MaterialError>(m, "MaterialError", PyExc_ValueError);

    py::class_<Material, std::shared_ptr<Material>>(m, "Material")
        .def_property_readonly("name", [](const Material& x) { return x.stack().name(); })
        .def_property_readonly("transmissive", [](const Material& x) { return x.stack().transmissive(); })
        .def_property_readonly("num_interfaces", [](const Material& x) { return x.stack().num_interfaces(); })
        .def("to_json", [](const Material& x) { return material_to_json(x.stack().desc()).dump(); })
        .def("method", [](const Material& x, const std::string& name) { return std::string(method_name(x.method(name))); },
             py::arg("name") = "auto", py::call_guard<py::gil_scoped_release>());

    m.def("load_text", [](const std::string& text, const std::string& source) {
        return make_material(parse_material_text(text, source));
    });
    m.def("load_file", [](const std::string& path) {
        return make_material(load_material(path));
    });
    m.def("eval", &eval);
    m.def("albedo", &albedo);
    m.def("sample", &sample);
    m.def("pdf", &pdf);
    m.def("delta_probability", &delta_probability);
    m.def("lobe", &lobe);
    m.def("slice", &slice);
    m.def("directions_from_degrees", &directions_from_degrees);
    m.def("row_seed", &row_seed);
}
