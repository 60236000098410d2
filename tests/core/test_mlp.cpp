// The network, its optimizer and its file format (spec 4.2), knowing nothing of the game.
#include <cmath>

#include "casevac/learn/adam.h"
#include "casevac/learn/mlp.h"
#include "support.h"

using namespace casevac;

namespace {

using MlpD = BasicMlp<double>;

// A 5-6-6-4 network with random weights and biases (so that every parameter matters).
MlpD random_network(Rng& rng) {
  MlpD mlp({5, 6, 6, 4}, 0.24, rng);
  for (double& p : mlp.parameters()) p = 2 * rng.uniform01() - 1;
  return mlp;
}

Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  Eigen::MatrixXd m(rows, cols);
  for (double& x : m.reshaped()) x = 4 * rng.uniform01() - 2;
  return m;
}

}  // namespace

TEST_CASE("the network's layout: Keras's 25-25-25-4 and 81-81-81-4 parameter counts") {
  Rng rng(1);
  CHECK(Mlp({25, 25, 25, 4}, 0.24f, rng).parameters().size() == 1404);
  CHECK(Mlp({81, 81, 81, 4}, 0.24f, rng).parameters().size() == 13612);
  const Mlp mlp({3, 2, 4}, 0.24f, rng);
  CHECK(mlp.layer_count() == 2);
  CHECK(mlp.weights(0).rows() == 2);
  CHECK(mlp.weights(0).cols() == 3);
  CHECK(mlp.weights_offset(1) == 2 * 3 + 2);
  CHECK(mlp.biases(1).size() == 4);
}

TEST_CASE("Glorot-uniform weights within sqrt(6 / (fan_in + fan_out)), zero biases") {
  Rng rng(7);
  const Mlp mlp({81, 81, 81, 4}, 0.24f, rng);
  for (int l = 0; l < mlp.layer_count(); ++l) {
    const double limit = std::sqrt(6.0 / (mlp.widths()[l] + mlp.widths()[l + 1]));
    CHECK(mlp.weights(l).cwiseAbs().maxCoeff() <= limit);
    CHECK(mlp.weights(l).cwiseAbs().maxCoeff() > 0.95 * limit);  // the whole range is used
    CHECK(std::abs(mlp.weights(l).mean()) < 0.05 * limit);
    CHECK(mlp.biases(l).isZero());
  }
}

TEST_CASE("forward: dense layers, LeakyReLU(alpha) on hidden layers, linear output") {
  Rng rng(3);
  Mlp mlp({2, 2, 1}, 0.24f, rng);
  // weights(0) = [[1, -1], [2, 0]] (column-major), biases(0) = [0, -1]; weights(1) = [1, 1], 0.5
  mlp.parameters() << 1, 2, -1, 0, 0, -1, 1, 1, 0.5f;
  Mlp::Workspace work;
  Eigen::MatrixXf x(2, 2);
  x << 1, 0, 3, 1;  // samples (1, 3) and (0, 1)
  const Eigen::MatrixXf y = mlp.forward(x, work);
  // sample 1: z = (1 - 3, 2 - 1) = (-2, 1) -> (-0.48, 1) -> 0.52 + 0.5
  // sample 2: z = (-1, -1) -> (-0.24, -0.24) -> -0.48 + 0.5
  CHECK(y(0, 0) == doctest::Approx(1.02f));
  CHECK(y(0, 1) == doctest::Approx(0.02f));
}

TEST_CASE("loss_gradient matches finite differences (double network), for both losses") {
  for (Loss kind : {Loss::kMeanSquared, Loss::kHuber}) {
    CAPTURE(static_cast<int>(kind));
    Rng rng(11);
    MlpD mlp = random_network(rng);
    const Eigen::MatrixXd x = random_matrix(5, 3, rng);
    const Eigen::MatrixXd targets = random_matrix(4, 3, rng);
    MlpD::Workspace work;
    Eigen::VectorXd gradient(mlp.parameters().size());
    const double loss = mlp.loss_gradient(x, targets, work, gradient, kind);
    const Eigen::MatrixXd outputs = mlp.forward(x, work);
    const Eigen::ArrayXXd e = (outputs - targets).array().abs();
    const double huber = (e <= 1).select(0.5 * e.square(), e - 0.5).sum() / 12;
    CHECK((e > 1).any());  // both of Huber's pieces are exercised
    CHECK((e <= 1).any());
    // the mean over 4 x 3
    CHECK(loss == doctest::Approx(kind == Loss::kHuber ? huber : e.square().sum() / 12));

    const double h = 1e-6;
    Eigen::VectorXd numeric(gradient.size());
    Eigen::VectorXd scratch(gradient.size());
    for (Eigen::Index i = 0; i < gradient.size(); ++i) {
      const double saved = mlp.parameters()[i];
      mlp.parameters()[i] = saved + h;
      const double up = mlp.loss_gradient(x, targets, work, scratch, kind);
      mlp.parameters()[i] = saved - h;
      const double down = mlp.loss_gradient(x, targets, work, scratch, kind);
      mlp.parameters()[i] = saved;
      numeric[i] = (up - down) / (2 * h);
    }
    const double relative = (numeric - gradient).norm() / (numeric.norm() + gradient.norm());
    CHECK(relative < 1e-7);
    CHECK((numeric - gradient).cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("the Huber loss: squared within 1 of the target, linear beyond; its gradient clipped") {
  // One linear unit with zero weight and bias: outputs 0 against targets 0.5 and -3, so errors
  // -0.5 and 3. Huber: (0.125 + 2.5) / 2; its bias gradient (-0.5 + 1) / 2, the large error
  // clipped to 1. The squared error: (0.25 + 9) / 2, gradient 2 (-0.5 + 3) / 2.
  MlpD mlp = *MlpD::from_parameters({1, 1}, 0.24, Eigen::VectorXd::Zero(2));
  Eigen::MatrixXd x(1, 2);
  x << 1, 1;
  Eigen::MatrixXd targets(1, 2);
  targets << 0.5, -3;
  MlpD::Workspace work;
  Eigen::VectorXd gradient(2);
  CHECK(mlp.loss_gradient(x, targets, work, gradient, Loss::kHuber) == doctest::Approx(1.3125));
  CHECK(gradient[1] == doctest::Approx(0.25));
  CHECK(mlp.loss_gradient(x, targets, work, gradient, Loss::kMeanSquared) ==
        doctest::Approx(4.625));
  CHECK(gradient[1] == doctest::Approx(2.5));
}

TEST_CASE("the float network's gradient agrees with the double one to float precision") {
  Rng rng(12);
  const MlpD reference = random_network(rng);
  const Eigen::MatrixXd x = random_matrix(5, 16, rng);
  const Eigen::MatrixXd targets = random_matrix(4, 16, rng);
  const Mlp single =
      *Mlp::from_parameters(reference.widths(), 0.24f, reference.parameters().cast<float>());
  MlpD::Workspace work_d;
  Mlp::Workspace work_f;
  Eigen::VectorXd gradient_d(reference.parameters().size());
  Eigen::VectorXf gradient_f(reference.parameters().size());
  reference.loss_gradient(x, targets, work_d, gradient_d);
  single.loss_gradient(x.cast<float>(), targets.cast<float>(), work_f, gradient_f);
  const Eigen::VectorXd difference = gradient_f.cast<double>() - gradient_d;
  CHECK(difference.norm() / gradient_d.norm() < 1e-5);
}

TEST_CASE("Adam: the first steps by hand (Keras's form, epsilon added to sqrt(v))") {
  // lr 1e-3, beta1 0.9, beta2 0.999, epsilon 1e-7; parameters (1, -1).
  // Step 1, g = (0.5, -2): m = 0.1 g, v = 0.001 g^2, lr_1 = 1e-3 sqrt(0.001) / 0.1, so
  //   p0 = 1 - lr_1 * 0.05 / (sqrt(0.00025) + 1e-7) = 0.9990000063245154 (Algorithm 1's epsilon
  //   placement would give 0.9990000002).
  // Steps 2 and 3, g = (0.1, 1) then (-0.3, 0): the same recurrences (values from Python).
  BasicAdam<double> adam(2);
  Eigen::VectorXd p(2);
  p << 1, -1;
  adam.update(p, Eigen::Vector2d(0.5, -2));
  CHECK(adam.steps() == 1);
  CHECK(std::abs(p[0] - 0.9990000063245154) < 1e-15);
  CHECK(std::abs(p[1] - -0.9990000015811363) < 1e-15);
  adam.update(p, Eigen::Vector2d(0.1, 1));
  CHECK(std::abs(p[0] - 0.9981969703286983) < 1e-15);
  CHECK(std::abs(p[1] - -0.9987336649182836) < 1e-15);
  adam.update(p, Eigen::Vector2d(-0.3, 0));
  CHECK(std::abs(p[0] - 0.9979862585034396) < 1e-15);
  CHECK(std::abs(p[1] - -0.9985277859061176) < 1e-15);

  Adam single(2);  // float32, as Keras trains
  Eigen::VectorXf q(2);
  q << 1, -1;
  single.update(q, Eigen::Vector2f(0.5f, -2.0f));
  CHECK(q[0] == doctest::Approx(0.9990000063245154).epsilon(1e-7));
}

TEST_CASE("Adam on the network fits a small regression") {
  Rng rng(5);
  Mlp mlp({2, 8, 8, 1}, 0.24f, rng);
  Adam adam(mlp.parameters().size(), AdamConfig{.learning_rate = 1e-2});
  Eigen::MatrixXf x(2, 16);
  Eigen::MatrixXf y(1, 16);
  for (int i = 0; i < 16; ++i) {
    x(0, i) = static_cast<float>(i % 4) / 3;
    x(1, i) = static_cast<float>(i / 4) / 3;
    y(0, i) = 3 * x(0, i) - 2 * x(1, i) + 1;
  }
  Mlp::Workspace work;
  Eigen::VectorXf gradient(mlp.parameters().size());
  const float first = mlp.loss_gradient(x, y, work, gradient);
  float loss = first;
  for (int step = 0; step < 500; ++step) {
    loss = mlp.loss_gradient(x, y, work, gradient);
    adam.update(mlp.parameters(), gradient);
  }
  CHECK(first > 1.0f);
  CHECK(loss < 1e-3f);
}

TEST_CASE("save_mlp / load_mlp round-trip bit for bit") {
  Rng rng(9);
  Mlp mlp({25, 25, 25, 4}, 0.24f, rng);
  for (float& p : mlp.parameters()) p = static_cast<float>(rng.uniform01() * 1e3 - 500);
  mlp.parameters()[0] = 1e-30f;
  mlp.parameters()[1] = -0.0f;
  const std::string text = save_mlp(mlp);
  const auto loaded = load_mlp(text);
  REQUIRE(loaded.ok());
  CHECK(loaded->widths() == mlp.widths());
  CHECK(loaded->leaky_alpha() == 0.24f);
  CHECK(loaded->parameters() == mlp.parameters());
  CHECK(save_mlp(*loaded) == text);
  CHECK(text.rfind(R"({"format":"casevac-mlp")", 0) == 0);
}

TEST_CASE("load_mlp rejects malformed networks with the field") {
  Rng rng(9);
  const std::string good = save_mlp(Mlp({2, 3, 4}, 0.24f, rng));
  auto error_of = [](const std::string& text) {
    const auto loaded = load_mlp(text);
    REQUIRE_FALSE(loaded.ok());
    return loaded.error().message;
  };
  CHECK(error_of("{") == "mlp: not a JSON object");
  std::string bomb = R"({"format":"casevac-mlp","layers":)";
  bomb.append(100'000, '[').append(100'000, ']').append("}");
  CHECK(error_of(bomb) ==
        "mlp: arrays and objects nested deeper than the limit of 64 levels (at byte 96)");
  CHECK(error_of("[1]") == "mlp: not a JSON object");
  std::string text = good;
  text.replace(text.find("casevac-mlp"), 11, "other");
  CHECK(error_of(text) == "mlp: format: must be \"casevac-mlp\"");
  text = good;
  text.replace(text.find("[2,3,4]"), 7, "[2,3,5]");
  CHECK(error_of(text) == "mlp: layers[1].weights: must hold 5 rows");
  text = good;
  text.replace(text.find("\"biases\":["), 10, "\"biases\":[1,");
  CHECK(error_of(text) == "mlp: layers[0].biases: must be an array of 3 numbers");
  text = good;
  text.replace(text.find("0.24"), 4, "1.5");
  CHECK(error_of(text) == "mlp: leaky_alpha must be in [0, 1)");
}
