"""The ``toonlab`` command: serve, render, regress."""

from __future__ import annotations

import argparse
import ipaddress
import json
import logging
import sys
from pathlib import Path

from .config import REPO_ROOT, Settings, get_settings
from .preset import Preset


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def cmd_serve(args: argparse.Namespace) -> int:
    import uvicorn

    from .api.app import create_app
    from .api.security import http_protocol

    overrides: dict[str, object] = {}
    if args.host:
        overrides["host"] = args.host
    if args.port:
        overrides["port"] = args.port
    settings = get_settings().model_copy(update=overrides)
    if args.allow_host:
        settings.allowed_hosts = [*settings.allowed_hosts, *args.allow_host]
    if not _is_loopback(settings.host):
        if not args.expose:
            print(
                f"refusing to bind {settings.host}: that serves the playground to other machines. "
                "Pass --expose to do it anyway.",
                file=sys.stderr,
            )
            return 2
        print(
            f"WARNING: binding {settings.host}:{settings.port}. Anyone who can reach this address "
            "can render (CPU time), read presets and shaders, and upload meshes; saving and "
            "deleting still need the token below. Requests must name an allowed Host "
            f"(localhost, 127.0.0.1, [::1]{''.join(', ' + h for h in settings.allowed_hosts)}); "
            "add yours with --allow-host.",
            file=sys.stderr,
        )
    _log_to_stderr()
    app = create_app(settings)
    print(f"toonlab: http://{settings.host}:{settings.port}/  (write token: {app.state.token})")
    uvicorn.run(
        app,
        host=settings.host,
        port=settings.port,
        ws_per_message_deflate=False,
        http=http_protocol(),  # refuses absolute-form targets (server/api/security.py)
        log_level="info",
    )
    return 0


def _log_to_stderr() -> None:
    """Our own messages (stream errors, file watching) beside uvicorn's, in its format."""
    handler = logging.StreamHandler()
    handler.setFormatter(logging.Formatter("%(levelname)s:     %(name)s: %(message)s"))
    logger = logging.getLogger("toonlab")
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)


def _parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError("size is WIDTHxHEIGHT, e.g. 512x512") from None
    return w, h


def _pool(settings: Settings):  # noqa: ANN202 - the pool type pulls in multiprocessing
    from .worker.pool import WorkerPool
    from .worker.protocol import WorkerConfig

    pool = WorkerPool(
        WorkerConfig.from_settings(settings),
        deadline=settings.job_deadline_s,
        start_timeout=settings.worker_start_timeout_s,
        keep_spare=False,
    )
    pool.start()
    return pool


def cmd_render(args: argparse.Namespace) -> int:
    from pydantic import ValidationError

    from .worker.protocol import WorkerError

    try:
        data = json.loads(Path(args.preset).read_text(encoding="utf-8"))
        if args.size:
            data["size"] = list(args.size)
        preset = Preset.model_validate(data)
    except (OSError, json.JSONDecodeError) as exc:
        print(f"cannot read {args.preset}: {exc}", file=sys.stderr)
        return 2
    except ValidationError as exc:
        print(f"invalid preset {args.preset}:\n{exc}", file=sys.stderr)
        return 2
    settings = get_settings()
    pool = _pool(settings)
    try:
        reply = pool.call(
            {
                "op": "render",
                "preset": preset.model_dump(mode="json"),
                "target": args.target,
                "time": args.time,
            }
        )
    except WorkerError as exc:
        print(f"render failed ({exc.kind}): {json.dumps(exc.detail, indent=2)}", file=sys.stderr)
        return 1
    finally:
        pool.close()
    Path(args.output).write_bytes(reply["png"])
    print(
        f"wrote {args.output} ({preset.width}x{preset.height}, render {reply['render_ms']:.1f} ms,"
        f" encode {reply['encode_ms']:.1f} ms)"
    )
    return 0


def _progress(done: int, total: int, label: str) -> None:
    """A progress bar redrawn in place on a terminal, one line per step in a log."""
    width = 30
    filled = width * done // max(total, 1)
    bar = "#" * filled + "." * (width - filled)
    if sys.stderr.isatty():
        sys.stderr.write(f"\r[{bar}] {done}/{total} {label:<40.40}")
        if done == total:
            sys.stderr.write("\n")
    else:
        sys.stderr.write(f"[{bar}] {done}/{total} {label}\n")
    sys.stderr.flush()


def cmd_regress(args: argparse.Namespace) -> int:
    from .preset_store import PresetStore
    from .regress import Regression, write_json, write_junit

    settings = get_settings()
    store = PresetStore(settings.presets_dir)
    presets, broken = store.load_all()
    if args.preset:
        wanted = set(args.preset)
        presets = [p for p in presets if p.name in wanted]
        missing = wanted - {p.name for p in presets}
        if missing:
            print(f"unknown presets: {', '.join(sorted(missing))}", file=sys.stderr)
            return 2
    for name, reason in broken.items():
        print(f"broken preset file {name}.json: {reason}", file=sys.stderr)
    if not presets:
        print("no presets to check", file=sys.stderr)
        return 2
    pool = _pool(settings)
    try:
        gl = pool.gl_info
        renderer = f"{gl['renderer']} | {gl['version']}"
        regression = Regression(settings.golden_dir, Path(args.report), renderer)

        def render(preset: Preset) -> bytes:
            return pool.call({"op": "render", "preset": preset.model_dump(mode="json")})["png"]

        outcomes = []
        for i, preset in enumerate(presets):
            _progress(i, len(presets), preset.name)
            outcomes.append(regression.check(preset, render, update=args.update))
        _progress(len(presets), len(presets), "done")
    finally:
        pool.close()
    print(f"renderer now: {renderer}")
    col = max(len(o.name) for o in outcomes) + 2
    print(f"{'preset':<{col}} {'status':<8} {'differ':>8}  golden made by / message")
    for o in outcomes:
        made = o.golden_renderer or "-"
        print(f"{o.name:<{col}} {o.status:<8} {o.fraction:>8.3%}  {made}")
        if o.status not in ("passed", "updated"):
            print(f"{'':<{col}} {o.message}")
    bad = [o for o in outcomes if o.status in ("failed", "missing", "error")]
    passed = sum(o.status == "passed" for o in outcomes)
    if args.update:
        print(f"{len(outcomes)} goldens written by {renderer}")
    else:
        print(f"regress: {passed} passed, {len(bad)} failed")
    if args.junit:
        write_junit(outcomes, Path(args.junit))
        print(f"JUnit report: {args.junit}")
    if args.json:
        write_json(outcomes, renderer, Path(args.json))
        print(f"JSON report: {args.json}")
    return 1 if bad or broken else 0


def cmd_gl(args: argparse.Namespace) -> int:
    """The EGL devices and what each renders with (the setting TOONLAB_EGL_DEVICE picks one)."""
    from .render.gl_context import create_context, describe

    found = []
    for index in range(args.max_devices):
        try:
            ctx = create_context(index)
        except RuntimeError as exc:
            if index == 0:
                print(f"no EGL device: {exc}", file=sys.stderr)
                return 1
            break  # EGL numbers its devices from 0 up: the first failure is the end
        info = describe(ctx)
        ctx.release()
        found.append({"device": index, **info})
        print(f"device {index}: {info['renderer']} | {info['version']}")
    if args.json:
        Path(args.json).write_text(json.dumps(found, indent=2, default=str))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="toonlab", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    serve = sub.add_parser("serve", help="serve the playground and the REST API")
    serve.add_argument("--host", help="address to bind (default 127.0.0.1)")
    serve.add_argument("--port", type=int, help="port (default 8000)")
    serve.add_argument(
        "--expose", action="store_true", help="allow binding an address other than loopback"
    )
    serve.add_argument(
        "--allow-host",
        action="append",
        default=[],
        metavar="NAME",
        help="also accept this Host header (repeatable)",
    )
    serve.set_defaults(func=cmd_serve)

    render = sub.add_parser("render", help="render a preset file to PNG")
    render.add_argument("preset", help="preset JSON file")
    render.add_argument("-o", "--output", required=True, help="output PNG")
    render.add_argument("--size", type=_parse_size, help="override the size, WIDTHxHEIGHT")
    render.add_argument("--target", default="final", help="render target (default final)")
    render.add_argument("--time", type=float, default=0.0, help="seconds, for animation")
    render.set_defaults(func=cmd_render)

    regress = sub.add_parser("regress", help="compare every preset with its golden image")
    regress.add_argument(
        "--update",
        action="store_true",
        help="rebaseline: write the goldens from this machine's renders",
    )
    regress.add_argument("--junit", metavar="FILE", help="write a JUnit XML report")
    regress.add_argument(
        "--report",
        default=str(REPO_ROOT / "regress-report"),
        help="folder for actual and diff images of failures",
    )
    regress.add_argument("--preset", action="append", help="only this preset (repeatable)")
    regress.add_argument("--json", metavar="FILE", help="write every preset's outcome as JSON")
    regress.set_defaults(func=cmd_regress)

    gl = sub.add_parser("gl", help="list the EGL devices and their renderers")
    gl.add_argument("--json", metavar="FILE", help="also write them, with their limits, as JSON")
    gl.add_argument("--max-devices", type=int, default=16, help=argparse.SUPPRESS)
    gl.set_defaults(func=cmd_gl)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
