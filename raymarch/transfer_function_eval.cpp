#include "raymarch/transfer_function_eval.h"

namespace fluoray {

TransferFunctionConstants CommitTransferFunction(const TransferFunction &tf, const Volume &volume,
                                                 float k) {
    TransferFunctionConstants c;
    ValueNormalization n = Normalization(volume);
    c.normScale = n.scale;
    c.normBias = n.bias;
    c.s = ScalarScale(volume);
    c.invert = tf.invert;
    c.lo = tf.low;
    c.hi = tf.high;
    c.w = tf.softness;
    c.boundary = tf.boundary;
    c.offset = tf.offset > 0.0f ? tf.offset : 1e-6f;
    c.e = 1.0f / (tf.gamma3d > 0.0f ? tf.gamma3d : 1e-6f);
    c.tMin = c.e < 1.0f ? (1.0f - c.e) * 1e-5f : 0.0f;
    c.tMax = c.e > 1.0f ? 0.9999f : 1.0f;
    c.p = tf.AlphaPower();
    c.k = k;
    c.colorByT = c.p <= 1.1f;
    c.color = EffectiveColor(tf);
    c.alpha = tf.alpha;
    c.solid = !tf.alphaEnabled;
    return c;
}

}  // namespace fluoray
