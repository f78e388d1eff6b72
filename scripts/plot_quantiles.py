#!/usr/bin/python3
"""Renders the latest e2dc/QuantileSummary as a PNG of each candidate's return distribution.

    rosrun e2dc plot_quantiles.py _topic:=/actor_0/quantiles _output:=/tmp/quantiles.png
        [_count:=1] [_timeout:=30]

Waits for `count` summaries on `topic` (default: quantiles in the node's namespace), then draws the
last one: the quantile function of min(Z1, Z2) for each of the L candidates (return against
fraction), with each candidate's mean and UCB score in the legend and the chosen one bold. No
display is needed (matplotlib's Agg backend). With _count:=0 it keeps redrawing on every message.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rospy  # noqa: E402
from e2dc.msg import QuantileSummary  # noqa: E402


def render(msg, path):
    """Draws one summary into path; returns the number of candidates drawn."""
    L, N, A = msg.candidates, msg.summary_quantiles, msg.action_dim
    fig, ax = plt.subplots(figsize=(8, 5), dpi=100)
    if N == 0:
        ax.bar(range(L), msg.mean)
        ax.set_xlabel("candidate")
        ax.set_ylabel("Q (scalar critic)")
    else:
        values = np.asarray(msg.values, dtype=float).reshape(L, N)
        taus = np.asarray(msg.fractions, dtype=float)
        actions = np.asarray(msg.actions, dtype=float).reshape(L, A)
        for l in range(L):
            chosen = l == msg.chosen
            label = "a=%s mean %.2f score %.2f%s" % (
                np.array2string(actions[l], precision=2, max_line_width=40), msg.mean[l],
                msg.score[l], " (chosen)" if chosen else "")
            ax.plot(taus, values[l], drawstyle="steps-mid", linewidth=2.5 if chosen else 1.0,
                    label=label, zorder=3 if chosen else 2)
        ax.set_xlabel("fraction tau")
        ax.set_ylabel("return quantile Z(s, a, tau)")
        ax.legend(fontsize=6, loc="upper left")
    level = {"ucb": " lambda %g" % msg.lambda_, "cvar": " risk level %g" % msg.risk_level}
    ax.set_title("episode %d step %d, policy version %d, rule %s%s" % (
        msg.episode, msg.step, msg.policy_version, msg.rule, level.get(msg.rule, "")))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return L


def main():
    rospy.init_node("plot_quantiles", anonymous=True)
    topic = rospy.get_param("~topic", "quantiles")
    path = rospy.get_param("~output", "quantiles.png")
    count = int(rospy.get_param("~count", 1))
    timeout = float(rospy.get_param("~timeout", 30.0))
    if count <= 0:
        rospy.Subscriber(topic, QuantileSummary, lambda m: render(m, path), queue_size=1)
        rospy.spin()
        return 0
    msg = None
    try:
        for _ in range(count):
            msg = rospy.wait_for_message(topic, QuantileSummary, timeout=timeout)
    except rospy.ROSException as e:
        rospy.logerr("plot_quantiles.py: no summary on %s: %s", rospy.resolve_name(topic), e)
        return 1
    n = render(msg, path)
    rospy.loginfo("plot_quantiles.py: %d candidates of %s -> %s", n, rospy.resolve_name(topic), path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
