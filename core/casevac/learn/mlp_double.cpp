// BasicMlp<double>: the network's passes instantiated for double (see mlp_passes.h).
#include "casevac/learn/mlp_passes.h"

namespace casevac {

template class BasicMlp<double>;

}  // namespace casevac
