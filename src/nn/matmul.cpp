#include "e2dc/nn/matmul.h"

#include <omp.h>

#include <atomic>
#include <cstring>
#include <oneapi/dnnl/dnnl.hpp>
#include <stdexcept>

#include "e2dc/util/threads.h"
#include "e2dc/util/time_split.h"

namespace e2dc {
namespace nn {

namespace {

std::atomic<int> gInCall{0};

const dnnl::engine& engine() {
  static const dnnl::engine e(dnnl::engine::kind::cpu, 0);
  return e;
}

// One stream per calling thread (a CPU stream runs primitives in its caller).
dnnl::stream& stream() {
  thread_local dnnl::stream s(engine());
  return s;
}

// oneDNN (OpenMP runtime) reads the calling thread's OpenMP thread count both when it plans a
// primitive and when it runs one: keep it at the core's.
void syncThreads() {
  const int t = e2dc::threads();
  if (omp_get_max_threads() != t) omp_set_num_threads(t);
}

using dt = dnnl::memory::data_type;

// A (rows x cols) operand, row-major, or its transpose when trans (stored cols x rows).
dnnl::memory::desc operand(int rows, int cols, bool trans, dt type) {
  const dnnl::memory::dims strides =
      trans ? dnnl::memory::dims{1, rows} : dnnl::memory::dims{cols, 1};
  return dnnl::memory::desc({rows, cols}, type, strides);
}

}  // namespace

struct MatMul::Impl {
  MatMulShape shape;
  int threads = 1;
  dnnl::matmul prim;
  dnnl::memory a, b, bias, c, scratch;
  size_t scratchBytes = 0;
  const char* impl = "";
};

MatMul::MatMul() = default;
MatMul::MatMul(MatMul&&) noexcept = default;
MatMul& MatMul::operator=(MatMul&&) noexcept = default;
MatMul::~MatMul() = default;

MatMul::MatMul(const MatMulShape& s) : impl_(std::make_unique<Impl>()) {
  syncThreads();
  Impl& p = *impl_;
  p.shape = s;
  p.threads = e2dc::threads();
  const dt in = s.precision == Precision::kBfloat16 ? dt::bf16 : dt::f32;
  const auto aMd = operand(s.m, s.k, s.transA, in);
  const auto bMd = operand(s.k, s.n, s.transB, in);
  const auto cMd = operand(s.m, s.n, false, dt::f32);
  const auto biasMd = dnnl::memory::desc({1, s.n}, dt::f32, dnnl::memory::format_tag::ab);
  dnnl::primitive_attr attr;
  attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
  if (s.accumulate) {
    dnnl::post_ops po;
    po.append_sum(1.0f);
    attr.set_post_ops(po);
  }
  const auto desc =
      s.bias ? dnnl::matmul::desc(aMd, bMd, biasMd, cMd) : dnnl::matmul::desc(aMd, bMd, cMd);
  const dnnl::matmul::primitive_desc pd(desc, attr, engine());
  p.prim = dnnl::matmul(pd);
  p.impl = pd.impl_info_str();
  p.scratchBytes = pd.scratchpad_desc().get_size();
  p.a = dnnl::memory(aMd, engine(), DNNL_MEMORY_NONE);
  p.b = dnnl::memory(bMd, engine(), DNNL_MEMORY_NONE);
  p.c = dnnl::memory(cMd, engine(), DNNL_MEMORY_NONE);
  if (s.bias) p.bias = dnnl::memory(biasMd, engine(), DNNL_MEMORY_NONE);
  p.scratch = dnnl::memory(pd.scratchpad_desc(), engine(), DNNL_MEMORY_NONE);
}

const MatMulShape& MatMul::shape() const {
  return impl_->shape;
}
int MatMul::threads() const {
  return impl_->threads;
}
size_t MatMul::scratchpadBytes() const {
  return impl_->scratchBytes;
}
const char* MatMul::implementation() const {
  return impl_->impl;
}

void MatMul::run(const void* a, const void* b, const float* bias, float* c,
                 void* scratchpad) const {
  Impl& p = *impl_;
  // set_data_handle and the C execute call: the C++ execute() would build an argument map here.
  p.a.set_data_handle(const_cast<void*>(a));
  p.b.set_data_handle(const_cast<void*>(b));
  p.c.set_data_handle(c);
  if (p.shape.bias) p.bias.set_data_handle(const_cast<float*>(bias));
  if (p.scratchBytes) p.scratch.set_data_handle(scratchpad);
  dnnl_exec_arg_t args[5] = {{DNNL_ARG_SRC, p.a.get()},
                             {DNNL_ARG_WEIGHTS, p.b.get()},
                             {DNNL_ARG_DST, p.c.get()},
                             {DNNL_ARG_SCRATCHPAD, p.scratch.get()},
                             {DNNL_ARG_BIAS, p.bias ? p.bias.get() : nullptr}};
  const int nargs = p.shape.bias ? 5 : 4;
  syncThreads();
  ProductTimer timer;
  gInCall.fetch_add(1);
  const dnnl_status_t st = dnnl_primitive_execute(p.prim.get(), stream().get(), nargs, args);
  gInCall.fetch_sub(1);
  if (st != dnnl_success) throw std::runtime_error("oneDNN matmul failed");
}

void toBfloat16(const float* x, size_t n, uint16_t* out) {
  const long long N = static_cast<long long>(n);
#pragma omp parallel for schedule(static) if (N >= (1 << 16))
  for (long long i = 0; i < N; ++i) out[i] = toBfloat16(x[i]);
}

bool inOneDnnCall() {
  return gInCall.load(std::memory_order_relaxed) > 0;
}

}  // namespace nn
}  // namespace e2dc
