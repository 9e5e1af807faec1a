"""Where the page's main thread goes during a draft drag, in Chromium.

    PYTHONPATH=. python bench/drag_profile.py [--seconds 8] [--rounds 2] [--top 15] [--web DIR]

The reference scene of browser_latency.py (cel two-tone teapot, 512x512), the threshold slider
moved on every animation frame with the pointer held (draft frames), as a person's drag.
For each round, a drag unprofiled: frames painted per second and the CPU Chromium used (all its
processes, from /proc: the cost of the page to a machine whose worker needs the same cores);
then the same drag profiled: the renderer's main-thread time per second from the DevTools
Performance domain (tasks, script, layout, style) with layouts per input, and the page's own
functions by self time from the sampling profiler, so what is page-side shows by name. A last
drag under the timeline trace splits the main thread's time by kind (Paint, Layout, ...).
--web serves another copy of web/ (an older commit's,
from `git archive COMMIT web | tar -x -C DIR`), to compare pages on the same server and machine.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from bench.browser_latency import DRAG, open_live_page, server_env  # noqa: E402
from bench.processes import cpu_ms, descendants  # noqa: E402
from server.devserver import dev_server  # noqa: E402

METRICS = (
    "TaskDuration",
    "ScriptDuration",
    "LayoutDuration",
    "RecalcStyleDuration",
    "LayoutCount",
    "RecalcStyleCount",
)
# Trace events of the renderer's main thread worth naming (durations summed per name).
TRACE_CATEGORIES = "devtools.timeline,disabled-by-default-devtools.timeline,v8"


def _chromium_cpu_s() -> float:
    """CPU seconds used so far by this process's Chromium descendants (browser, renderer, GPU
    and utility processes), from /proc: what the page costs the machine, whatever the load."""
    total = 0.0
    for pid in descendants(os.getpid()):
        try:
            if b"chromium" in Path(f"/proc/{pid}/cmdline").read_bytes():
                total += cpu_ms(pid)
        except OSError:  # gone meanwhile
            continue
    return total / 1000.0


def _metrics(cdp) -> dict[str, float]:  # noqa: ANN001
    got = {m["name"]: m["value"] for m in cdp.send("Performance.getMetrics")["metrics"]}
    return {k: got.get(k, 0.0) for k in METRICS}


def _self_times(profile: dict) -> dict[str, float]:
    """ms of self time per function of the page's own modules (/js/...); a native function (a
    DOM or V8 built-in) is named with the page function that called it."""
    nodes = {n["id"]: n for n in profile["nodes"]}
    parent = {c: n["id"] for n in profile["nodes"] for c in n.get("children", [])}
    dt = profile.get("timeDeltas", [])
    per_node: dict[int, float] = defaultdict(float)
    for sample, delta in zip(profile.get("samples", []), dt[1:] + [0], strict=False):
        per_node[sample] += delta / 1000

    def page_name(node_id: int | None) -> str | None:
        while node_id is not None:
            frame = nodes[node_id]["callFrame"]
            url = frame.get("url", "")
            if "/js/" in url:
                name = frame.get("functionName") or "(anonymous)"
                return f"{name} ({url.split('/js/')[-1]}:{frame.get('lineNumber', 0) + 1})"
            node_id = parent.get(node_id)
        return None

    out: dict[str, float] = defaultdict(float)
    for node_id, ms in per_node.items():
        frame = nodes[node_id]["callFrame"]
        name = frame.get("functionName") or "(anonymous)"
        if name in ("(idle)", "(program)", "(garbage collector)", "(root)"):
            out[name] += ms
        elif "/js/" in frame.get("url", ""):
            out[page_name(node_id) or name] += ms
        else:
            caller = page_name(parent.get(node_id))
            out[f"native: {name}" + (f" <- {caller}" if caller else "")] += ms
    return out


def profile_drag(url: str, seconds: float, rounds: int, top: int) -> list[dict]:
    from playwright.sync_api import sync_playwright

    results = []
    with sync_playwright() as p:
        browser, page = open_live_page(p, url)
        cdp = page.context.new_cdp_session(page)
        cdp.send("Performance.enable")
        cdp.send("Profiler.enable")
        cdp.send("Profiler.setSamplingInterval", {"interval": 500})
        page.evaluate("window.toonlab.live.draft.dragging = true")
        page.evaluate(DRAG, 2.0)  # warm-up
        for _ in range(rounds):
            cpu = _chromium_cpu_s()
            drag = page.evaluate(DRAG, seconds)  # unprofiled: the fps and CPU figures
            cpu = _chromium_cpu_s() - cpu
            before = _metrics(cdp)
            cdp.send("Profiler.start")
            profiled = page.evaluate(DRAG, seconds)
            profile = cdp.send("Profiler.stop")["profile"]
            after = _metrics(cdp)
            secs = drag["seconds"]
            psecs = profiled["seconds"]
            per_s = {k: (after[k] - before[k]) * 1000 / psecs for k in METRICS if "Count" not in k}
            inputs = max(1, profiled["inputs"])
            counts = {k: (after[k] - before[k]) / inputs for k in METRICS if "Count" in k}
            selfs = _self_times(profile)
            results.append(
                {
                    "fps": drag["frames"] / secs,
                    "inputs_per_s": drag["inputs"] / secs,
                    "chromium_cores": cpu / secs,
                    "chromium_cpu_ms_per_frame": cpu * 1000 / max(1, drag["frames"]),
                    "latency_ms_median": statistics.median(drag["latencies"])
                    if drag["latencies"]
                    else None,
                    "main_thread_ms_per_s": per_s,
                    "per_input": counts,
                    "page_js_ms_per_s": sum(
                        v for k, v in selfs.items() if not k.startswith(("native", "("))
                    )
                    / psecs,
                    "top": sorted(((v / psecs, k) for k, v in selfs.items()), reverse=True)[:top],
                }
            )
        # One more drag under the timeline trace: the main thread's time by kind of work.
        browser.start_tracing(page=page, categories=TRACE_CATEGORIES.split(","))
        drag = page.evaluate(DRAG, seconds)
        trace = json.loads(browser.stop_tracing())
        page.evaluate("window.toonlab.live.draft.dragging = false")
        browser.close()
    fps = drag["frames"] / drag["seconds"]
    results.append({"trace": _main_thread_work(trace, drag["seconds"]), "fps": fps})
    return results


def _main_thread_work(trace: dict, seconds: float) -> list[tuple[float, str]]:
    """ms per second of drag by trace event name, top-level events of the renderer's main thread
    (nested events are inside their parent's time, so only the outermost of each kind counts)."""
    events = trace["traceEvents"] if isinstance(trace, dict) else trace
    main = {
        (e["pid"], e["tid"])
        for e in events
        if e.get("name") == "thread_name" and e.get("args", {}).get("name") == "CrRendererMain"
    }
    totals: dict[str, float] = defaultdict(float)
    for e in events:
        if (e.get("pid"), e.get("tid")) in main and e.get("ph") == "X" and "dur" in e:
            totals[e["name"]] += e["dur"] / 1000
    return sorted(((ms / seconds, name) for name, ms in totals.items()), reverse=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=8.0)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--top", type=int, default=15)
    parser.add_argument("--web", type=Path, help="serve this web/ folder instead of the repo's")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="toonlab-bench-"))
    env = server_env(tmp)
    if args.web:
        env["TOONLAB_WEB_DIR"] = str(args.web.resolve())
    try:
        with dev_server(env, tmp / "server.log") as dev:
            results = profile_drag(dev.url, args.seconds, args.rounds, args.top)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    *rounds, traced = results
    for i, r in enumerate(rounds, 1):
        m = r["main_thread_ms_per_s"]
        print(
            f"round {i}: {r['fps']:.1f} fps (draft drag, {r['inputs_per_s']:.0f} inputs/s), "
            f"frame latency median {r['latency_ms_median']:.1f} ms; Chromium used "
            f"{r['chromium_cores']:.2f} cores, {r['chromium_cpu_ms_per_frame']:.1f} ms CPU a frame"
        )
        print("  profiled drag (the same, with the sampling profiler on):")
        print(
            f"  renderer main thread per second of drag: tasks {m['TaskDuration']:.0f} ms, "
            f"script {m['ScriptDuration']:.0f}, layout {m['LayoutDuration']:.0f}, "
            f"style {m['RecalcStyleDuration']:.0f}; the page's own JS (self time) "
            f"{r['page_js_ms_per_s']:.1f} ms"
        )
        c = r["per_input"]
        print(
            f"  per input (a slider value): {c['LayoutCount']:.2f} layouts, "
            f"{c['RecalcStyleCount']:.2f} style recalculations"
        )
        for ms, name in r["top"]:
            print(f"    {ms:7.2f} ms/s  {name}")
    print(f"traced drag: {traced['fps']:.1f} fps; the main thread's work, ms per second of drag:")
    for ms, name in traced["trace"][: args.top]:
        print(f"    {ms:7.2f} ms/s  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
