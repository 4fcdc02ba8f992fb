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

// buf.reset(r) (transparent over r) for a buffer reused frame after frame inside `image`: one
// that must grow is given room for the whole image at once. That is address space only (a page
// is mapped when first written), so a larger rectangle in a later frame faults in only the pages
// no earlier frame wrote (PartialImage::reset counts that as a growth), where growing to fit
// would move to a fresh allocation and fault in every page again (~5 us a 4 KiB page here: 8 ms
// for a 640x640 region).
void resetWithinImage(PartialImage& buf, const Rect& r, const Rect& image);

}  // namespace br
