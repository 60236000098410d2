// BasicMlp<float>: the network's passes instantiated for float (see mlp_passes.h).
#include "casevac/learn/mlp_passes.h"

namespace casevac {

template class BasicMlp<float>;

}  // namespace casevac
