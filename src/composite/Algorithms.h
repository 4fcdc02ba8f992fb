// Factories of the compositors, one per algorithm file; Registry.cpp picks them by name.
#pragma once
#include <memory>

#include "composite/Compositor.h"

namespace br {

std::unique_ptr<Compositor> makeDirectSend();
std::unique_ptr<Compositor> makeBinarySwap();
std::unique_ptr<Compositor> makeRadixK(int k = 8);
std::unique_ptr<Compositor> makeTreeComposite();
std::unique_ptr<Compositor> makeReduceComposite();
std::unique_ptr<Compositor> makeAutoCompositor();

}  // namespace br
