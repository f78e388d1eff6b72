#!/usr/bin/python3
"""Publishes the candidates' return distributions of the latest e2dc/QuantileSummary as an image.

    rosrun e2dc quantile_image_node.py quantiles:=/actor_0/quantiles [_rate:=2] [_width:=640]
        [_height:=480]

View ~image with any sensor_msgs/Image viewer (RViz, rqt_image_view, Debian's ros-image-view).

Subscribes to `quantiles` and publishes sensor_msgs/Image (rgb8, width x height pixels) on `~image`
at most `rate` times a second: each picture shows the newest summary that arrived since the last
one (older ones are skipped, no work queues up); nothing is published while no new summary comes.
The picture: for each of the L candidates the distribution of min(Z1, Z2) as a curve through
(quantile, fraction), i.e. the CDF, with the chosen candidate bold and its mean dashed; a scalar
critic (summary_quantiles = 0) draws each candidate's mean as a vertical line. Malformed summaries
(wrong sizes, non-finite numbers) are refused with a rate-limited warning. No display is needed
(matplotlib's Agg backend); render() works without ROS.
"""
import math
import sys
import threading

import matplotlib

matplotlib.use("Agg")
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
import numpy as np  # noqa: E402

MIN_SIDE, MAX_SIDE = 64, 4096  # pixels
MAX_RATE = 60.0  # Hz
MAX_LEGEND = 8  # candidates named in the legend (the chosen one always)
DPI = 100


def _field(msg, name, default=None):
    if isinstance(msg, dict):
        return msg.get(name, default)
    return getattr(msg, name, default)


def _lambda(msg):
    # genpy names the field `lambda` lambda_ (a Python keyword); a plain object may use either.
    value = _field(msg, "lambda_")
    return float(_field(msg, "lambda", 0.0) if value is None else value)


def check(msg):
    """Why msg cannot be drawn ('' when it can)."""
    L, N, A = (int(_field(msg, k, 0)) for k in ("candidates", "summary_quantiles", "action_dim"))
    if L < 1:
        return "no candidates"
    sizes = {"values": L * N, "fractions": N, "mean": L, "score": L}
    optional = {"std": L, "actions": L * A}  # may be left empty
    for name, n in list(sizes.items()) + list(optional.items()):
        value = _field(msg, name)
        a = np.asarray(() if value is None else value, dtype=float).ravel()
        if len(a) != n and not (name in optional and len(a) == 0):
            return "%s has %d values, expected %d (candidates %d, summary_quantiles %d, " \
                   "action_dim %d)" % (name, len(a), n, L, N, A)
        if not np.all(np.isfinite(a)):
            return "%s is not finite" % name
    chosen = int(_field(msg, "chosen", 0))
    if chosen >= L:
        return "chosen %d is not below candidates %d" % (chosen, L)
    if not (math.isfinite(_lambda(msg)) and math.isfinite(float(_field(msg, "risk_level", 0.0)))):
        return "lambda or risk_level is not finite"
    return ""


def title(msg):
    """Episode/step, policy version, rule (with lambda or risk level) and the chosen score."""
    rule = _field(msg, "rule", "") or "?"
    lam, risk = _lambda(msg), float(_field(msg, "risk_level", 0.0))
    if lam != 0.0:
        rule += " lambda %g" % lam
    if risk != 0.0:
        rule += " risk level %g" % risk
    chosen = int(_field(msg, "chosen", 0))
    text = "episode %d step %d, policy version %d\nrule %s, chosen %d of %d, score %.4g" % (
        int(_field(msg, "episode", 0)), int(_field(msg, "step", 0)),
        int(_field(msg, "policy_version", 0)), rule, chosen, int(_field(msg, "candidates", 0)),
        float(_field(msg, "score")[chosen]))
    if _field(msg, "random", False):
        text += " (random warm-up action sent)"
    return text


class Renderer:
    """One figure, reused for every picture of one size."""

    def __init__(self, width, height):
        self.width, self.height = width, height
        self.fig = Figure(figsize=(width / DPI, height / DPI), dpi=DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_subplot(1, 1, 1)
        # Fixed margins in pixels: no layout pass per picture.
        self.fig.subplots_adjust(left=min(0.4, 58.0 / width), right=1 - min(0.2, 12.0 / width),
                                 bottom=min(0.4, 42.0 / height), top=1 - min(0.4, 40.0 / height))

    def render(self, msg):
        """msg drawn as a height x width x 3 uint8 array; check(msg) must be ''."""
        L, N = int(_field(msg, "candidates")), int(_field(msg, "summary_quantiles"))
        chosen = int(_field(msg, "chosen", 0))
        mean = np.asarray(_field(msg, "mean"), dtype=float)
        score = np.asarray(_field(msg, "score"), dtype=float)
        ax = self.ax
        ax.clear()
        colors = matplotlib.colormaps["tab10"].colors
        # The chosen one last, on top; the legend names the first MAX_LEGEND others.
        order = [l for l in range(L) if l != chosen] + [chosen]
        if N > 0:
            values = np.asarray(_field(msg, "values"), dtype=float).reshape(L, N)
            taus = np.asarray(_field(msg, "fractions"), dtype=float)
            for i, l in enumerate(order):
                is_chosen = l == chosen
                label = ("%d%s: mean %.4g, score %.4g" % (l, " chosen" if is_chosen else "",
                                                         mean[l], score[l])
                         if is_chosen or i < MAX_LEGEND else None)
                ax.plot(values[l], taus, color="black" if is_chosen else colors[l % 10],
                        linewidth=2.6 if is_chosen else 1.2, alpha=1.0 if is_chosen else 0.75,
                        marker="o", markersize=3.5 if is_chosen else 2.0, label=label,
                        zorder=3 if is_chosen else 2)
            ax.axvline(mean[chosen], color="black", linestyle="--", linewidth=1.0, zorder=3,
                       label="mean of %d" % chosen)
            ax.set_ylabel("fraction tau (CDF)")
            ax.set_xlabel("return quantile of min(Z1, Z2)")
        else:
            for i, l in enumerate(order):
                is_chosen = l == chosen
                label = ("%d%s: Q %.4g" % (l, " chosen" if is_chosen else "", mean[l])
                         if is_chosen or i < MAX_LEGEND else None)
                ax.axvline(mean[l], color="black" if is_chosen else colors[l % 10],
                           linewidth=2.6 if is_chosen else 1.2, label=label,
                           zorder=3 if is_chosen else 2)
            lo, hi = mean.min(), mean.max()
            pad = 0.1 * (hi - lo) if hi > lo else max(1.0, 0.1 * abs(hi))
            ax.set_xlim(lo - pad, hi + pad)
            ax.set_yticks([])
            ax.set_ylabel("scalar critic: no distribution")
            ax.set_xlabel("mean return Q(s, a)")
        ax.set_ylim(0.0, 1.0)
        ax.grid(alpha=0.3)
        # CDFs rise from lower left to upper right: the upper left is where they are not.
        ax.legend(fontsize=7, loc="upper left", framealpha=0.8)
        ax.set_title(title(msg), fontsize=9)
        self.canvas.draw()
        img = np.asarray(self.canvas.buffer_rgba())[:, :, :3]
        # Float figure sizes can round a pixel off: crop or pad to exactly height x width.
        img = img[:self.height, :self.width]
        if img.shape[:2] != (self.height, self.width):
            img = np.pad(img, ((0, self.height - img.shape[0]), (0, self.width - img.shape[1]),
                               (0, 0)), mode="edge")
        return np.ascontiguousarray(img, dtype=np.uint8)


_renderers = {}


def render(msg, width=640, height=480):
    """msg (a QuantileSummary, or any object or dict with its fields) as a height x width x 3
    uint8 RGB array; raises ValueError when check(msg) refuses it."""
    why = check(msg)
    if why:
        raise ValueError(why)
    key = (int(width), int(height))
    if key not in _renderers:
        _renderers[key] = Renderer(*key)
    return _renderers[key].render(msg)


def settings(get_param):
    """(rate, width, height) from get_param(name, default), or raises ValueError saying why."""
    try:
        rate = float(get_param("~rate", 2.0))
        width = get_param("~width", 640)
        height = get_param("~height", 480)
        if not all(isinstance(v, int) or (isinstance(v, str) and v.strip().isdigit())
                   for v in (width, height)):
            raise ValueError
        width, height = int(width), int(height)
    except (TypeError, ValueError):
        raise ValueError("~rate must be a number and ~width, ~height whole numbers of pixels")
    if not (math.isfinite(rate) and 0.0 < rate <= MAX_RATE):
        raise ValueError("~rate %g Hz is not in (0, %g]" % (rate, MAX_RATE))
    for name, v in (("~width", width), ("~height", height)):
        if not MIN_SIDE <= v <= MAX_SIDE:
            raise ValueError("%s %d pixels is not in [%d, %d]" % (name, v, MIN_SIDE, MAX_SIDE))
    return rate, width, height


class Node:
    def __init__(self, rospy, Image, QuantileSummary, rate, width, height):
        self.rospy, self.Image = rospy, Image
        self.rate, self.width, self.height = rate, width, height
        self.renderer = Renderer(width, height)
        self.lock = threading.Lock()
        self.latest = None  # the newest good summary not drawn yet
        self.received = self.refused = self.skipped = self.published = 0
        self.pub = rospy.Publisher("~image", Image, queue_size=1, latch=True)
        self.sub = rospy.Subscriber("quantiles", QuantileSummary, self.on_summary, queue_size=1,
                                    buff_size=1 << 22, tcp_nodelay=True)

    def on_summary(self, msg):
        why = check(msg)
        with self.lock:
            self.received += 1
            if why:
                self.refused += 1
                refused = self.refused
            else:
                if self.latest is not None:
                    self.skipped += 1
                self.latest = msg
        if why:
            self.rospy.logwarn_throttle(5.0, "quantile_image_node: refusing a summary on %s: %s "
                                        "(%d refused so far)" % (self.sub.resolved_name, why,
                                                                 refused))

    def spin(self):
        rospy = self.rospy
        rospy.loginfo("quantile_image_node: %s -> %s, %dx%d rgb8, at most %g Hz",
                      self.sub.resolved_name, self.pub.resolved_name, self.width, self.height,
                      self.rate)
        period = rospy.Rate(self.rate)
        while not rospy.is_shutdown():
            with self.lock:
                msg, self.latest = self.latest, None
            if msg is not None:
                self.publish(msg)
            try:
                period.sleep()
            except rospy.ROSInterruptException:
                break
        rospy.loginfo("quantile_image_node: %d summaries received, %d refused, %d superseded "
                      "before being drawn, %d images published", self.received, self.refused,
                      self.skipped, self.published)

    def publish(self, msg):
        try:
            pixels = self.renderer.render(msg)
        except Exception as e:  # a picture that fails must not end the node
            self.rospy.logwarn_throttle(5.0, "quantile_image_node: drawing failed: %r" % e)
            return
        img = self.Image()
        img.header.stamp, img.header.frame_id = msg.header.stamp, msg.header.frame_id
        img.height, img.width = pixels.shape[:2]
        img.encoding = "rgb8"
        img.is_bigendian = 0
        img.step = 3 * img.width
        img.data = pixels.tobytes()
        self.pub.publish(img)
        self.published += 1


def main():
    import rospy
    from e2dc.msg import QuantileSummary
    from sensor_msgs.msg import Image

    rospy.init_node("quantile_image")
    try:
        rate, width, height = settings(rospy.get_param)
    except ValueError as e:
        rospy.logfatal("quantile_image_node: %s", e)
        return 2
    Node(rospy, Image, QuantileSummary, rate, width, height).spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
