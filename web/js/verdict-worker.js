// The compare view's worker: regress's verdict (image-rule.js) on one frame, off the main thread.

import { compareImages } from "./image-rule.js";

self.onmessage = ({ data }) => {
  const result = compareImages(data.actual, data.reference, data.tolerance);
  self.postMessage(result, [result.diff.buffer]);
};
