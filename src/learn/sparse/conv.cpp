#include "trussseg/learn/sparse/conv.hpp"

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <cmath>

#include "trussseg/learn/precision.hpp"

namespace trussseg::learn::sparse {

namespace {

using torch::Tensor;

/// Rows per parallel chunk of a gather or scatter: enough work (about 64 KiB of floats) that
/// handing a chunk to another thread costs less than copying it.
std::int64_t row_grain(std::int64_t channels) { return std::max<std::int64_t>(64, 16384 / std::max<std::int64_t>(channels, 1)); }

/// dst[r] = src[rows[r]] for r < n, into the first n rows of a contiguous buffer (no allocation:
/// one buffer serves every kernel offset of a pass).
void gather_rows(const Tensor& src, const Tensor& rows, Tensor& dst) {
  const std::int64_t n = rows.numel(), c = src.size(1);
  if (n == 0) return;
  if (!src.is_cpu()) {
    at::index_select_out(dst, src, 0, rows);
    return;
  }
  const std::int64_t* idx = rows.data_ptr<std::int64_t>();
  AT_DISPATCH_FLOATING_TYPES_AND(at::kBFloat16, src.scalar_type(), "gather_rows", [&] {
    const scalar_t* s = src.data_ptr<scalar_t>();
    scalar_t* d = dst.data_ptr<scalar_t>();
    at::parallel_for(0, n, row_grain(c), [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t r = b; r < e; ++r) std::copy_n(s + idx[r] * c, c, d + r * c);
    });
  });
}

template <typename Out, typename In>
void scatter_add_loop(Out* o, const In* s, const std::int64_t* idx, std::int64_t n, std::int64_t c) {
  at::parallel_for(0, n, row_grain(c), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t r = b; r < e; ++r) {
      Out* dst = o + idx[r] * c;
      const In* src = s + r * c;
      for (std::int64_t k = 0; k < c; ++k) dst[k] += Out(src[k]);
    }
  });
}

/// out[rows[r]] += values[r] for every r; the rows are distinct (one kernel offset's side of the
/// pairs), so on the CPU the rows are split between threads without locks. `values` may be bf16
/// products: they are added in out's precision.
void scatter_add_rows(Tensor& out, const Tensor& rows, const Tensor& values) {
  if (rows.numel() == 0) return;
  if (!out.is_cpu()) {
    out.index_add_(0, rows, values.to(out.scalar_type()));
    return;
  }
  const Tensor v = values.contiguous();
  const std::int64_t n = rows.numel(), c = out.size(1);
  const std::int64_t* idx = rows.data_ptr<std::int64_t>();
  AT_DISPATCH_FLOATING_TYPES(out.scalar_type(), "scatter_add_rows", [&] {
    if (v.scalar_type() == at::kBFloat16)
      scatter_add_loop(out.data_ptr<scalar_t>(), v.data_ptr<c10::BFloat16>(), idx, n, c);
    else
      scatter_add_loop(out.data_ptr<scalar_t>(), v.data_ptr<scalar_t>(), idx, n, c);
  });
}

/// The precision the products of a pass run in: the features and weights in the features' type
/// (fp32), or bf16 copies of both (precision.hpp; a no-op for weights kept in bf16); accumulations
/// stay in the features' own type.
struct Operands {
  Tensor x, w;
  Operands(const Tensor& features, const Tensor& weight, bool bf16)
      : x(bf16 ? features.to(at::kBFloat16) : features), w(weight.to(x.scalar_type())) {}
};

/// The rows of offset u on the gather side and the scatter side of a pass.
struct OffsetRows {
  Tensor gather, scatter;
};

/// What both implementations share: which index array is read from and which is written to.
struct Plan {
  const KernelMap& map;
  bool transposed;
  std::int64_t rows_in() const { return transposed ? map.out_rows : map.in_rows; }
  std::int64_t rows_out() const { return transposed ? map.in_rows : map.out_rows; }
  OffsetRows rows(int u) const {
    const auto b = map.start[std::size_t(u)], e = map.start[std::size_t(u) + 1];
    Tensor i = map.in.slice(0, b, e), o = map.out.slice(0, b, e);
    return transposed ? OffsetRows{o, i} : OffsetRows{i, o};
  }
  bool identity(int u) const { return u == map.identity_offset; }
};

/// The rows a bf16 product of `pairs` gathered rows is computed for: rounded up to one of eight
/// sizes per octave (at most 1/8 more rows). oneDNN makes its bf16 matmul primitive per shape, a JIT
/// compile each, and every scan gives every kernel offset of every layer a new row count: without
/// the rounding a training step spent more time making primitives than running them
/// (docs/results/learned-runtime.md). The extra rows are zeros or earlier rows' values, never scattered.
std::int64_t product_rows(std::int64_t pairs, bool bf16) {
  if (!bf16 || pairs <= 64) return bf16 ? 64 : pairs;
  const int octave = 63 - __builtin_clzll(std::uint64_t(pairs));
  const std::int64_t step = std::int64_t(1) << (octave - 3);
  return (pairs + step - 1) / step * step;
}

/// The most rows a product of any gathered offset (the identity offset is not) takes: the size of
/// the buffers one pass reuses for every offset.
std::int64_t max_gathered_rows(const KernelMap& map, bool bf16) {
  std::int64_t m = 0;
  for (int u = 0; u < map.volume(); ++u)
    if (u != map.identity_offset && map.pairs(u) > 0) m = std::max(m, product_rows(map.pairs(u), bf16));
  return m;
}

// Per offset: gather its input rows into one reused buffer, one matrix product into another, and
// scatter-add the products; nothing is allocated inside the loop, so the time left beside the
// products is the memory traffic of the gather and the scatter.
Tensor forward_pass(const Tensor& features, const Tensor& weight, const Plan& plan, bool bf16) {
  const Operands a(features, weight, bf16);
  Tensor out = torch::zeros({plan.rows_out(), weight.size(2)}, features.options());
  const std::int64_t most = max_gathered_rows(plan.map, bf16);
  // Zeros at first: a rounded product's extra rows are then always finite.
  Tensor gathered = torch::zeros({most, a.x.size(1)}, a.x.options()), product = torch::empty({most, a.w.size(2)}, a.x.options());
  for (int u = 0; u < plan.map.volume(); ++u) {
    if (plan.identity(u)) {
      if (bf16)
        out.add_(at::mm(a.x, a.w[u]));
      else
        out.addmm_(a.x, a.w[u]);
      continue;
    }
    const std::int64_t p = plan.map.pairs(u);
    if (p == 0) continue;
    const OffsetRows r = plan.rows(u);
    const std::int64_t rows = product_rows(p, bf16);
    Tensor g = gathered.narrow(0, 0, rows), prod = product.narrow(0, 0, rows);
    gather_rows(a.x, r.gather, g);
    at::mm_out(prod, g, a.w[u]);
    scatter_add_rows(out, r.scatter, prod);
  }
  return out;
}

class ConvFunction : public torch::autograd::Function<ConvFunction> {
 public:
  // The map's index tensors are saved, not the map: the manager may be gone by the backward pass.
  static Tensor forward(torch::autograd::AutogradContext* ctx, Tensor x, Tensor w, Tensor in, Tensor out,
                        std::vector<std::int64_t> start, std::int64_t identity, std::int64_t in_rows,
                        std::int64_t out_rows, bool transposed, bool bf16) {
    ctx->save_for_backward({x, w, in, out});
    ctx->saved_data["bf16"] = bf16;
    ctx->saved_data["start"] = start;
    ctx->saved_data["identity"] = identity;
    ctx->saved_data["in_rows"] = in_rows;
    ctx->saved_data["out_rows"] = out_rows;
    ctx->saved_data["transposed"] = transposed;
    const KernelMap map = rebuild(w, in, out, std::move(start), identity, in_rows, out_rows);
    return forward_pass(x, w, Plan{map, transposed}, bf16);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const Tensor &x = saved[0], &w = saved[1];
    const KernelMap map = rebuild(w, saved[2], saved[3], ctx->saved_data["start"].toIntVector(),
                                  ctx->saved_data["identity"].toInt(), ctx->saved_data["in_rows"].toInt(),
                                  ctx->saved_data["out_rows"].toInt());
    const Plan plan{map, ctx->saved_data["transposed"].toBool()};
    const bool bf16 = ctx->saved_data["bf16"].toBool();
    const Tensor g_full = grads[0].contiguous();
    const Operands a(x, w, bf16);
    const Tensor g = bf16 ? g_full.to(at::kBFloat16) : g_full;
    Tensor gx, gw;
    const bool want_x = ctx->needs_input_grad(0), want_w = ctx->needs_input_grad(1);
    if (want_x) gx = torch::zeros_like(x);
    if (want_w) gw = torch::zeros_like(w);
    const std::int64_t most = max_gathered_rows(map, bf16);
    Tensor gathered_g = torch::zeros({most, g.size(1)}, g.options()), gathered_x, product;
    if (want_w) gathered_x = torch::zeros({most, a.x.size(1)}, a.x.options());
    if (want_x) product = torch::empty({most, a.x.size(1)}, a.x.options());
    // gw[u] = x_u^T g_u: in bf16 the product comes back in bf16 and is widened into the fp32 gradient.
    auto weight_grad = [&](int u, const Tensor& xu, const Tensor& gu) {
      Tensor gwu = gw[u];
      if (bf16)
        gwu.copy_(at::mm(xu.t(), gu));
      else
        at::mm_out(gwu, xu.t(), gu);
    };
    for (int u = 0; u < map.volume(); ++u) {
      if (plan.identity(u)) {
        if (want_w) weight_grad(u, a.x, g);
        if (want_x) {
          if (bf16)
            gx.add_(at::mm(g, a.w[u].t()));
          else
            gx.addmm_(g, w[u].t());
        }
        continue;
      }
      const std::int64_t p = map.pairs(u);
      if (p == 0) continue;
      const OffsetRows r = plan.rows(u);
      const std::int64_t rows = product_rows(p, bf16);
      Tensor gu = gathered_g.narrow(0, 0, rows);
      gather_rows(g, r.scatter, gu);
      // The weight gradient sums over the rows: the extra ones must add nothing.
      if (rows > p) gu.narrow(0, p, rows - p).zero_();
      if (want_w) {
        Tensor xu = gathered_x.narrow(0, 0, rows);
        gather_rows(a.x, r.gather, xu);
        weight_grad(u, xu, gu);
      }
      if (want_x) {
        Tensor prod = product.narrow(0, 0, rows);
        at::mm_out(prod, gu, a.w[u].t());
        scatter_add_rows(gx, r.gather, prod);
      }
    }
    return {gx, gw, Tensor(), Tensor(), Tensor(), Tensor(), Tensor(), Tensor(), Tensor(), Tensor()};
  }

 private:
  static KernelMap rebuild(const Tensor& w, Tensor in, Tensor out, std::vector<std::int64_t> start, std::int64_t identity,
                           std::int64_t in_rows, std::int64_t out_rows) {
    KernelMap m;
    m.kernel = int(std::lround(std::cbrt(double(w.size(0)))));
    m.in_rows = in_rows;
    m.out_rows = out_rows;
    m.start = std::move(start);
    m.in = std::move(in);
    m.out = std::move(out);
    m.identity_offset = int(identity);
    return m;
  }
};

Tensor autograd_pass(const Tensor& x, const Tensor& w, const Plan& plan) {
  Tensor out = torch::zeros({plan.rows_out(), w.size(2)}, x.options());
  for (int u = 0; u < plan.map.volume(); ++u) {
    if (plan.identity(u)) {
      out = out + x.mm(w[u]);
      continue;
    }
    if (plan.map.pairs(u) == 0) continue;
    const OffsetRows r = plan.rows(u);
    out = out.index_add(0, r.scatter, x.index_select(0, r.gather).mm(w[u]));
  }
  return out;
}

}  // namespace

Tensor convolve(const Tensor& features, const Tensor& weight, const KernelMap& map, bool transposed,
                ConvBackward backward) {
  const Plan plan{map, transposed};
  if (features.dim() != 2 || features.size(0) != plan.rows_in())
    throw std::logic_error("sparse convolution: " + std::to_string(features.size(0)) + " feature rows for a map of " +
                           std::to_string(plan.rows_in()) + " input sites");
  if (weight.dim() != 3 || weight.size(0) != map.volume() || weight.size(1) != features.size(1))
    throw std::logic_error("sparse convolution: weight does not match the kernel or the input channels");
  const Tensor x = features.contiguous();
  const bool bf16 = bf16_products() && x.is_cpu();
  // Inference (or nothing to differentiate) skips the autograd node and the tensors it saves.
  if (!torch::GradMode::is_enabled() || !(x.requires_grad() || weight.requires_grad())) return forward_pass(x, weight, plan, bf16);
  if (backward == ConvBackward::autograd) return autograd_pass(x, weight, plan);
  return ConvFunction::apply(x, weight, map.in, map.out, map.start, std::int64_t(map.identity_offset), map.in_rows,
                             map.out_rows, transposed, bf16);
}

namespace {
thread_local bool bf16_weights = false;  // a Bf16WeightsScope is open on this thread
}  // namespace

Bf16WeightsScope::Bf16WeightsScope(bool active) : was_active_(bf16_weights) { bf16_weights = active; }
Bf16WeightsScope::~Bf16WeightsScope() { bf16_weights = was_active_; }

SparseConvImpl::SparseConvImpl(const SparseConvOptions& o) : options_(o) {
  if (o.in_channels < 1 || o.out_channels < 1 || o.kernel_size < 1 || o.stride < 1 || o.dilation < 1)
    throw std::logic_error("sparse convolution: channels, kernel, stride and dilation must be >= 1");
  const std::int64_t volume = std::int64_t(o.kernel_size) * o.kernel_size * o.kernel_size;
  const double sigma = std::sqrt(2.0 / double(volume * o.out_channels));
  if (bf16_weights)
    weight = register_parameter("weight", torch::empty({volume, o.in_channels, o.out_channels}, at::kBFloat16), false);
  else
    weight = register_parameter("weight", torch::randn({volume, o.in_channels, o.out_channels}).mul_(sigma));
  if (o.bias) bias = register_parameter("bias", torch::zeros({o.out_channels}));
}

SparseTensor SparseConvImpl::forward(const SparseTensor& x) {
  const auto& o = options_;
  Tensor f;
  int stride = x.stride;
  if (o.kernel_size == 1 && o.stride == 1) {
    // A linear layer: every site is its own only neighbour. Under bf16 autocast the product comes
    // back in bf16; the features stay in their own type between layers, as convolve returns them.
    const Tensor w = bf16_products() ? weight[0] : weight[0].to(x.feats.scalar_type());
    f = x.feats.mm(w).to(x.feats.scalar_type());
  } else if (!o.transposed) {
    stride = x.stride * o.stride;
    f = convolve(x.feats, weight, x.manager->kernel_map(x.stride, stride, o.kernel_size, o.dilation), false, o.backward);
  } else {
    if (x.stride % o.stride != 0 || !x.manager->has(x.stride / o.stride))
      throw std::logic_error("sparse transposed convolution: no finer sites at stride " + std::to_string(x.stride / o.stride));
    stride = x.stride / o.stride;
    f = convolve(x.feats, weight, x.manager->kernel_map(stride, x.stride, o.kernel_size, o.dilation), true, o.backward);
  }
  if (bias.defined()) f = f + bias;
  return {f, stride, x.manager};
}

SparseBatchNormImpl::SparseBatchNormImpl(int channels) {
  bn = register_module("bn", torch::nn::BatchNorm1d(torch::nn::BatchNorm1dOptions(channels).momentum(0.1).eps(1e-5)));
}

SparseTensor SparseBatchNormImpl::forward(const SparseTensor& x) {
  if (x.rows() == 0) return x;  // no site: nothing to normalize (and no statistics to learn)
  // One site has no variance to normalize by (libtorch refuses it in training): a scan or crop that
  // small reaches the coarsest stride as one voxel. It takes the running statistics instead.
  if (x.rows() == 1 && is_training())
    return x.with(torch::nn::functional::batch_norm(
        x.feats, bn->running_mean, bn->running_var,
        torch::nn::functional::BatchNormFuncOptions().weight(bn->weight).bias(bn->bias).training(false).eps(1e-5)));
  return x.with(bn->forward(x.feats));
}

SparseTensor relu(const SparseTensor& x) { return x.with(torch::relu(x.feats)); }

namespace {
void check_same_sites(const SparseTensor& a, const SparseTensor& b, const char* what) {
  if (a.manager != b.manager || a.stride != b.stride || a.rows() != b.rows())
    throw std::logic_error(std::string("sparse ") + what + ": tensors on different sites");
}
}  // namespace

SparseTensor cat(const SparseTensor& a, const SparseTensor& b) {
  check_same_sites(a, b, "concatenation");
  return a.with(torch::cat({a.feats, b.feats}, 1));
}

SparseTensor add(const SparseTensor& a, const SparseTensor& b) {
  check_same_sites(a, b, "addition");
  return a.with(a.feats + b.feats);
}

}  // namespace trussseg::learn::sparse
