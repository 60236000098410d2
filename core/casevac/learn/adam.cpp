#include "casevac/learn/adam.h"

#include <cmath>

#include "casevac/game/check.h"

namespace casevac {

template <class Scalar>
BasicAdam<Scalar>::BasicAdam(Eigen::Index parameter_count, const AdamConfig& config)
    : config_(config), m_(Vector::Zero(parameter_count)), v_(Vector::Zero(parameter_count)) {}

template <class Scalar>
void BasicAdam<Scalar>::update(Eigen::Ref<Vector> parameters,
                               const Eigen::Ref<const Vector>& gradient) {
  CASEVAC_ASSERT(parameters.size() == m_.size() && gradient.size() == m_.size());
  ++steps_;
  const double t = static_cast<double>(steps_);
  const auto rate =
      static_cast<Scalar>(config_.learning_rate * std::sqrt(1 - std::pow(config_.beta2, t)) /
                          (1 - std::pow(config_.beta1, t)));
  const auto new_weight1 = static_cast<Scalar>(1 - config_.beta1);
  const auto new_weight2 = static_cast<Scalar>(1 - config_.beta2);
  const auto epsilon = static_cast<Scalar>(config_.epsilon);
  m_.array() += new_weight1 * (gradient.array() - m_.array());
  v_.array() += new_weight2 * (gradient.array().square() - v_.array());
  parameters.array() -= rate * m_.array() / (v_.array().sqrt() + epsilon);
}

template class BasicAdam<float>;
template class BasicAdam<double>;

}  // namespace casevac
