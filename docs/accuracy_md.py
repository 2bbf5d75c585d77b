"""Renders docs/accuracy.md from docs/results.json (both written by docs/make-results.sh).

python3 docs/accuracy_md.py docs/results.json > docs/accuracy.md

Standard library only. Every figure comes from results.json; none is typed in here.
"""
import json
import statistics
import sys

NOCAL = "no calibration (what a user gets)"
CAL = "with the phone's calibration (tuned)"


def find(results, *words, calibrated=False):
    """The output of `pdr eval WORDS... [--phone-calibration] --json`, whatever else it was given."""
    for command, output in results["evaluations"].items():
        argv = command.split()
        argv = argv[argv.index("pdr") + 1:]
        if argv[:len(words)] == list(words) and ("--phone-calibration" in argv) == calibrated:
            return command, output
    sys.exit(f"accuracy_md: no 'pdr {' '.join(words)}' in results.json (run docs/make-results.sh)")


def pct(x):
    return f"{100 * x:.1f} %"


def named(rows, name):
    return next(r for r in rows if r["name"] == name)


def p50_p75(stats):
    return f"{stats['p50_deg']:.1f} / {stats['p75_deg']:.1f}"


def commands(cmd, cmd_cal):
    return f"{NOCAL}:\n\n    {cmd}\n\n{CAL}:\n\n    {cmd_cal}\n"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def track_section(results):
    cmd, plain = find(results, "eval", "track")
    cmd_cal, tuned = find(results, "eval", "track", calibrated=True)

    def both(fn):
        return [fn(plain), fn(tuned)]

    # ipin2023-track3 and ms-indoor-site1 carry no calibration sessions: --phone-calibration
    # leaves them as they are, so only the first column has a figure.
    none_to_give = "none to give"

    rows = [
        ["tyrex walking: mean error / distance walked, mean over the walking recordings"]
        + both(lambda r: f"{r['tyrex_walking_mean_pct']:.2f} %"),
    ]
    for dataset, place in (("ms", "ms-indoor-site1 (mall)"), ("ipin", "ipin2023-track3 (museum)")):
        def against(key, fmt):
            return [f"{fmt.format(plain['landmarks'][dataset][key])} against "
                    f"{fmt.format(plain['landmarks'][dataset + '-ahrs'][key])}", none_to_give]
        walks = plain["landmarks"][dataset]["walks"]
        rows += [
            [f"{place}, {walks} walks: median mean error / distance, absolute heading, "
             "pipeline against the textbook PDR headed by Android's orientation"]
            + against("median_mean_pct_absolute", "{:.2f} %"),
            [f"{place}: the same, one rotation fitted"] + against("median_mean_pct_fitted", "{:.2f} %"),
            [f"{place}: 75 % landmark error, absolute heading, pipeline against Android's orientation"]
            + against("p75_m_absolute", "{:.1f} m"),
        ]

    # The mall map-matched on its floor plans (pdr run --map-match): from the first waypoint as
    # the only fix, against the same pipeline unmatched; and from no fix at all.
    matched, unmatched = plain["landmarks"]["ms-matched"], plain["landmarks"]["ms"]
    ratio = matched["median_mean_pct_absolute"] / unmatched["median_mean_pct_absolute"]
    no_fix = plain["ms_matched_without_fix"]
    rows += [
        ["ms-indoor-site1 (mall), map-matched on the floor plan from the first waypoint: median mean "
         "error / distance, against the same pipeline unmatched"]
        + [f"{matched['median_mean_pct_absolute']:.2f} % against {unmatched['median_mean_pct_absolute']:.2f} % "
           f"({ratio:.2f}x)", none_to_give],
        ["ms-indoor-site1 (mall), map-matched: 75 % landmark error, against unmatched"]
        + [f"{matched['p75_m_absolute']:.1f} m against {unmatched['p75_m_absolute']:.1f} m", none_to_give],
        [f"ms-indoor-site1 (mall), map-matched with no fix: share of walks whose particles converge "
         f"within {no_fix['converged_within_s']:.0f} s"]
        + [f"{100 * no_fix['converged_share']:.0f} %", none_to_give],
    ]

    # Per tyrex group: the mean over its recordings of mean error / distance.
    def by_group(r):
        groups = {}
        for row in r["recordings"]:
            if row["dataset"] == "tyrex":
                groups.setdefault(row["group"], []).append(row["mean_pct_distance"])
        return {g: statistics.mean(v) for g, v in groups.items()}
    g_plain, g_tuned = by_group(plain), by_group(tuned)
    group_rows = [[g, str(sum(1 for r in plain["recordings"] if r["dataset"] == "tyrex" and r["group"] == g)),
                   f"{g_plain[g]:.2f} %", f"{g_tuned[g]:.2f} %"] for g in sorted(g_plain)]

    return section(
        "## Track: position error against the ground truth",
        commands(cmd, cmd_cal),
        ["`--phone-calibration` gives the tyrex recordings the calibration their user would make from",
         "the phone's calib_mag sessions; ipin2023-track3 and ms-indoor-site1 have no such sessions, so",
         "it leaves them as they are. Mean error / distance is over the points compared: tyrex's",
         "motion capture, the IPIN and mall logs' landmarks."],
        table(["what", NOCAL, CAL], rows),
        ["tyrex by mode and magnets (`Dist`: walked past magnets), mean over the recordings of mean",
         "error / distance:"],
        table(["group", "recordings", NOCAL, CAL], group_rows))


def section(title, command_lines, intro, summary_table, caption, detail_table):
    """A section of two tables: the summary after the commands and what they measure, then the
    detail under its caption."""
    return "\n".join([title, "", command_lines, *intro, "", summary_table, "", *caption, "", detail_table])


def heading_section(results):
    cmd, plain = find(results, "eval", "heading")
    cmd_cal, tuned = find(results, "eval", "heading", calibrated=True)

    def both(fn):
        return [fn(plain), fn(tuned)]

    def pooled(name, method):
        return both(lambda r: p50_p75(named(r["pooled"], name)["methods"][method]))

    def motion(name, method):
        return both(lambda r: p50_p75(named(r["by_motion"], name)["methods"][method]))

    rows = [
        ["NoDist walking, the streaming pipeline's own heading (what pdrd runs)"] + pooled("NoDist walking", "pipeline"),
        ["Dist walking (past magnets), the pipeline"] + pooled("Dist walking", "pipeline"),
        ["NoDist walking, the robust method (the evaluation's own strides)"] + pooled("NoDist walking", "robust"),
        ["Dist walking, the robust method"] + pooled("Dist walking", "robust"),
        ["NoDist walking, floor: a fixed device direction chosen in hindsight, headed with the "
         "captured orientation (not a method)"] + pooled("NoDist walking", "captured"),
        ["NoDist Swinging, the swing axis (beyond the paper)"] + motion("NoDist Swinging", "swing axis"),
    ]
    for name in ("NoDist Swinging", "NoDist FrontPocket", "NoDist BackPocket", "NoDist Pocket, front and back"):
        rows.append([f"{name}, PCA-GA against PCA"]
                    + both(lambda r: f"{p50_p75(named(r['by_motion'], name)['methods']['PCA-GA'])} against "
                                     f"{p50_p75(named(r['by_motion'], name)['methods']['PCA'])}"))

    motions = [m["name"] for m in plain["by_motion"]]
    motion_rows = [[m, str(named(plain["by_motion"], m)["strides"]),
                    p50_p75(named(plain["by_motion"], m)["methods"]["pipeline"]),
                    p50_p75(named(tuned["by_motion"], m)["methods"]["pipeline"])] for m in motions]

    return section(
        "## Heading: error per stride on tyrex-attitude, degrees, p50 / p75",
        commands(cmd, cmd_cal),
        ["Against the direction of the captured phone's displacement over each stride, one rotation per",
         "recording and method fitted in hindsight (the room's x axis is not north). Walking pools",
         "Texting, Phoning, Swinging, FrontPocket and BackPocket."],
        table(["what (p50 / p75, degrees)", NOCAL, CAL], rows),
        ["The pipeline's heading per motion (p50 / p75, degrees):"],
        table(["motion", "strides", NOCAL, CAL], motion_rows))


def steps_section(results):
    cmd, steps = find(results, "eval", "steps")
    summary = steps["oxford_steps"]["summary"]
    rows = [
        ["oxford-steps, median accuracy over traces", NOCAL, pct(summary["median_accuracy"])],
        ["oxford-steps, worst trace", NOCAL, pct(summary["worst_accuracy"])],
        ["oxford-steps, traces within 2 %", NOCAL, f"{summary['within_2_percent']} of {summary['traces']}"],
    ]
    placement_rows = [[p["placement"], p["pose"], NOCAL, str(p["traces"]), f"{p['detected']} of {p['true_steps']}",
                       pct(p["accuracy"]), pct(p["worst_accuracy"])]
                      for p in steps["oxford_steps"]["placements"]]
    by_motion = {}
    for r in steps["tyrex_attitude"]["recordings"]:
        by_motion.setdefault(r["motion"], []).append(r["ratio"])
    tyrex_rows = [[m, NOCAL, str(len(v)), f"{statistics.median(v):.3f}"] for m, v in sorted(by_motion.items())]
    return "\n".join([
        "## Steps: step count against the truth",
        "",
        f"    {cmd}",
        "",
        "Step counting uses no magnetometer, so there is no calibration to give it: every figure",
        f"is {NOCAL}.",
        "",
        table(["what", "calibration", "result"], rows),
        "",
        "oxford-steps per placement:",
        "",
        table(["placement", "pose", "calibration", "traces", "detected of true steps", "accuracy", "worst trace"], placement_rows),
        "",
        "tyrex-attitude, detected steps / steps from the motion capture's periodicity, median per motion:",
        "",
        table(["motion", "calibration", "recordings", "ratio"], tyrex_rows),
    ])


def modes_section(results):
    cmd, modes = find(results, "eval", "modes")
    rows = []
    for r in modes["results"]:
        rows.append([r["split"], r["method"], NOCAL, pct(r["state"]["accuracy"]), pct(r["pose"]["accuracy"]),
                     pct(r["combined"]["accuracy"]), pct(r["walking_running_combined_accuracy"])])
    return "\n".join([
        "## Motion modes: recognition accuracy on tyrex-attitude windows",
        "",
        f"    {cmd}",
        "",
        f"Subjects: {', '.join(modes['subjects'])}; every fold chooses its settings from its own training part.",
        f"The recogniser uses no magnetometer, so there is no calibration to give it: every figure is {NOCAL}.",
        "pdrd runs svm+trees with the vote (the row \"leave-one-subject-out, vote of ...\");",
        "leave-one-subject-out is the split that says what a new user gets.",
        "",
        table(["split", "method", "calibration", "state", "pose", "combined", "walking/running x pose"], rows),
    ])


def floors_section(results):
    cmd, floors = find(results, "eval", "floors")
    s = floors["summary"]
    scored = [log for log in floors["logs"] if "points" in log]
    changing = [log for log in scored if log["true_floor_changes"] > 0]
    rows = [
        ["surveyed points on the right floor", NOCAL, f"{s['right_floor']} of {s['points']} ({pct(s['share_right'])})"],
        ["false / missed floor changes", NOCAL, f"{s['false_floor_changes']} / {s['missed_floor_changes']}"],
    ]
    log_rows = [[log["recording"], f"{log['right_floor']} of {log['points']}",
                 f"{log['floor_changes']} ({log['by_stairs']} by stairs, {log['by_lift']} by lift)",
                 str(log["true_floor_changes"]),
                 f"{log['passing_with_stairs_state']} of {log['floor_passing_positions']}",
                 f"{log['stairs_positions']} of {log['positions']}"] for log in changing]
    flat = [log for log in scored if log["true_floor_changes"] == 0]
    return "\n".join([
        "## Floors: the barometer's floor at ipin2023-track3's surveyed points",
        "",
        f"    {cmd}",
        "",
        f"{s['logs_scored']} logs with a barometer, a storey of {s['floor_height_m']:g} m (the default). The first",
        "surveyed point gives the start's floor, as a first fix would; each later one is scored by the",
        "floor of the last position before it. The barometer needs no calibration: every figure is",
        f"{NOCAL}.",
        "",
        table(["what", "calibration", "result"], rows),
        "",
        "The logs whose floor changes (the movement state where a position passes a floor, and how many",
        "positions are Upstairs or Downstairs at all):",
        "",
        table(["log", "right floor", "floor changes", "true changes", "passing positions with the stairs state",
               "stairs positions"], log_rows),
        "",
        f"On the {len(flat)} logs that stay on one floor: "
        f"{sum(log['floor_changes'] for log in flat)} floor changes and "
        f"{sum(log['stairs_positions'] for log in flat)} of {sum(log['positions'] for log in flat)} positions "
        "called stairs.",
    ])


def headline_section(results):
    _, track = find(results, "eval", "track")
    _, track_cal = find(results, "eval", "track", calibrated=True)
    _, heading = find(results, "eval", "heading")
    _, heading_cal = find(results, "eval", "heading", calibrated=True)
    _, steps = find(results, "eval", "steps")
    _, modes = find(results, "eval", "modes")
    _, floors = find(results, "eval", "floors")
    vote = next(r for r in modes["results"]
                if r["method"] == "svm+trees" and r["split"].startswith("leave-one-subject-out, vote"))
    nodist = [p50_p75(named(h["pooled"], "NoDist walking")["methods"]["pipeline"]) for h in (heading, heading_cal)]
    dist = [p50_p75(named(h["pooled"], "Dist walking")["methods"]["pipeline"]) for h in (heading, heading_cal)]
    rows = [
        ["track, tyrex walking, mean error / distance", f"{track['tyrex_walking_mean_pct']:.2f} %",
         f"{track_cal['tyrex_walking_mean_pct']:.2f} %"],
        ["track, ipin2023-track3, 75 % landmark error, absolute heading",
         f"{track['ipin_p75_m_absolute']:.1f} m", "none to give"],
        ["track, ipin2023-track3, median mean error / distance, one rotation fitted",
         f"{track['ipin_median_mean_pct_fitted']:.2f} %", "none to give"],
        ["heading, tyrex NoDist walking, the pipeline, p50 / p75 degrees"] + nodist,
        ["heading, tyrex Dist walking, the pipeline, p50 / p75 degrees"] + dist,
        ["steps, oxford-steps, median accuracy over traces",
         pct(steps["oxford_steps"]["summary"]["median_accuracy"]), "none to give"],
        ["modes, walking/running x pose, leave-one-subject-out, after the vote",
         pct(vote["walking_running_combined_accuracy"]), "none to give"],
        ["floors, ipin2023-track3, surveyed points on the right floor (barometer)",
         pct(floors["summary"]["share_right"]), "none to give"],
    ]
    return "\n".join(["## Headline", "", table(["what", NOCAL, CAL], rows)])


def main():
    with open(sys.argv[1]) as f:
        results = json.load(f)
    print("\n\n".join([
        "# Accuracy on the shared datasets\n\n"
        "Generated by `bash docs/make-results.sh` from `docs/results.json`: do not edit, regenerate.\n"
        f"Every figure says whether it is {NOCAL} or {CAL}; the first comes first.\n"
        "The command lines are in results.json (`command_lines`), run from the project root.",
        headline_section(results),
        track_section(results),
        heading_section(results),
        steps_section(results),
        modes_section(results),
        floors_section(results),
    ]))


if __name__ == "__main__":
    main()
