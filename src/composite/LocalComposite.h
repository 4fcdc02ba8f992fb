// Compositing inside one process: the partial images of this rank's bricks are blended with
// `over` in visibility order, in parallel over image rows (each thread owns whole rows of the
// output, so no two threads write one pixel). This is the step before anything crosses MPI.
#pragma once
#include <vector>

#include "core/Image.h"

namespace br {

// out (premultiplied, initially transparent or holding what lies in front) receives
// front-to-back `over` of partials[order[0]], partials[order[1]], ...
void compositeInOrder(const std::vector<PartialImage>& partials, const std::vector<int>& order,
                      Image& out);
// The same into a partial image (this rank's bricks into the rank's rectangle, which holds
// every brick's rectangle).
void compositeInOrder(const std::vector<PartialImage>& partials, const std::vector<int>& order,
                      PartialImage& out);

}  // namespace br
