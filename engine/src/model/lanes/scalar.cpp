#include "scalar.hpp"

#include "quadmc/model/integrator.hpp"
#include "quadmc/model/state.hpp"

namespace quadmc::model::lanes {

const Kernel& scalar_kernel() {
  static const Kernel k = sse2::kernel(1);
  return k;
}

void dopri5_step(const Kernel& kernel, const Consts& k, const MeanWind& wind,
                 const Integrator& integrator, const StepIO& io) {
  const auto rhs = [&](double t, const StateVector& x) {
    StateVector dx;
    const double gust = wind.gust_speed(t);
    kernel.rhs(k, {x.data(), io.command, io.turbulence, io.factors, &gust, dx.data(), nullptr});
    return dx;
  };
  Dopri5Options opt;
  opt.rel_tol = integrator.rel_tol;
  opt.abs_tol = integrator.abs_tol;
  const StateVector x0 = Eigen::Map<const StateVector>(io.x);
  Eigen::Map<StateVector>(io.x) = dopri5_integrate(rhs, io.t, io.t + io.h, x0, opt);
  kernel.finish(k, io);
}

}  // namespace quadmc::model::lanes
