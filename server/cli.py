"""The toonlab command: serve, render (frames too), regress, sweep, gl."""

from __future__ import annotations

import argparse
import errno
import ipaddress
import json
import logging
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

# Nothing heavy at the top: ``serve`` starts the render workers' fork server before it imports
# the settings and the web side (main), so that both import at once (cold start).
if TYPE_CHECKING:
    from .config import Settings
    from .preset import Preset


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def cmd_serve(args: argparse.Namespace) -> int:
    from .config import get_settings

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
    from .worker.pool import server_pool

    pool = server_pool(settings)
    pool.launch()  # the first worker starts and warms up while the web side imports
    import uvicorn

    from . import startup_gc
    from .api.app import create_app
    from .api.security import http_protocol
    from .start_marks import mark

    mark("web: imports done")
    _log_to_stderr()
    app = create_app(settings, pool=pool)
    mark("web: app made")
    startup_gc.settle()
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


# Output suffixes drawn as vectors (the visible edges) instead of a PNG.
VECTOR_SUFFIXES = {".svg": "svg", ".pdf": "pdf"}


def _render_suffixes() -> str:
    """The suffixes ``render -o`` writes (the suffix is the format), for a refusal."""
    from .render.image_format_names import SUFFIXES

    return ", ".join([*SUFFIXES, *VECTOR_SUFFIXES])


def _image_options_problem(args: argparse.Namespace, fmt: str) -> str | None:
    """Why ``--quality`` or ``--depth`` do not fit a raster ``-o`` of format ``fmt``, or None."""
    from .render.image_format_names import MAX_QUALITY, MIN_QUALITY, PNG16_TARGETS, QUALITY_FORMATS

    if args.quality is not None:
        if fmt not in QUALITY_FORMATS:
            return "--quality is for .jpg, .jpeg and .webp (lossy); the others are lossless"
        if not MIN_QUALITY <= args.quality <= MAX_QUALITY:
            return f"--quality must be within {MIN_QUALITY}..{MAX_QUALITY}, not {args.quality}"
    if args.depth == 16 and fmt != "png":
        return "--depth 16 is for a .png"
    if args.depth == 16 and args.target not in PNG16_TARGETS:
        return (
            f"--depth 16 is for --target {' or '.join(PNG16_TARGETS)} (the G-buffer's views), "
            f"not {args.target}"
        )
    return None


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


def _fail(message: str, code: int = 2) -> int:
    """One line on stderr, and the exit status: 2 for what was asked, 1 for what failed."""
    print(f"toonlab: {message}", file=sys.stderr)
    return code


def _check_time(seconds: float) -> str | None:
    from .batch.animation import check_time

    return check_time(seconds)


def _unrenderable(preset: Preset, target: str, settings: Settings) -> str | None:
    """The server's limits (TOONLAB_MAX_SIZE) and the target name, as the API checks them."""
    from .failures import Unrenderable
    from .render_limits import check_renderable

    try:
        check_renderable(preset, target, settings)
    except Unrenderable as exc:
        return str(exc.errors[0]["msg"])
    return None


# What only a write fails with: a full disk, a spent quota, a read-only filesystem.
WRITE_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS})


def _why(exc: OSError) -> str:
    """What the OS said, in the words the API uses ("No space left on device"), no errno or
    path; a message of ours (a folder in the way) as it is."""
    return exc.strerror or str(exc)


def _unwritable(folder: Path, names: Sequence[str] = ()) -> str | None:
    """Why files cannot be written into ``folder`` (tried before anything renders), or None:
    no folder there and none can be made, no room or no permission, or a name taken by a
    folder."""
    from .atomic import check_writable

    try:
        check_writable(folder)
    except OSError as exc:
        return f"cannot write into {folder}: {_why(exc)}"
    for name in names:
        if (folder / name).is_dir():
            return f"cannot write {folder / name}: a folder is in the way"
    return None


def _read_preset(
    path: str, size: tuple[int, int] | None, settings: Settings | None = None
) -> Preset | str:
    """The preset file validated (with ``settings``: or the preset of that name in the presets
    folder), or the one-line reason it cannot be used."""
    from pydantic import ValidationError

    from .preset import Preset, clean_errors, error_summary

    try:
        if settings is None:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        else:
            data = _read_preset_doc(path, settings)
        if size:
            data["size"] = list(size)
        return Preset.model_validate(data)
    except (OSError, json.JSONDecodeError) as exc:
        return f"cannot read {path}: {exc}"
    except ValidationError as exc:
        return f"invalid preset {path}: {error_summary(clean_errors(exc.errors()), 'preset')}"
    except (TypeError, AttributeError):  # a JSON document that is not an object
        return f"invalid preset {path}: a preset is a JSON object"


def cmd_render(args: argparse.Namespace) -> int:
    from .atomic import write_atomic
    from .batch.animation import is_folder
    from .config import get_settings
    from .worker.protocol import WorkerError

    preset = _read_preset(args.preset, args.size)
    if isinstance(preset, str):
        return _fail(preset)
    settings = get_settings()
    problem = _check_time(args.time) or _unrenderable(preset, args.target, settings)
    if problem:
        return _fail(problem)
    if args.frames is not None:
        if args.depth != 8:
            return _fail("--depth is for one image, not --frames")
        return _render_frames(args, preset, settings)
    from .render.image_format_names import SUFFIXES

    suffix = Path(args.output).suffix.lower()
    vector = VECTOR_SUFFIXES.get(suffix)
    if (args.hidden or args.underlay) and vector is None:
        return _fail("--hidden and --underlay are for a vector drawing: -o FILE.svg or .pdf")
    if vector is not None and args.target != "final":
        return _fail(f"a .{vector} drawing is of the final frame's edges; --target is for PNG")
    output = Path(args.output)
    if is_folder(args.output):
        return _fail(f"cannot write {args.output}: a folder; name a file: {_render_suffixes()}")
    if vector is None and suffix not in SUFFIXES:
        return _fail(
            f"cannot write {args.output}: the suffix is the format; use {_render_suffixes()}"
        )
    image = None  # the worker's "image" format; None: the 8-bit PNG ("render") or a vector
    if vector is None:
        problem = _image_options_problem(args, SUFFIXES[suffix])
        if problem:
            return _fail(problem)
        image = "png16" if args.depth == 16 else SUFFIXES[suffix]
        image = None if image == "png" else image
    elif args.quality is not None or args.depth != 8:
        return _fail("--quality and --depth are for an image, not a vector drawing")
    problem = _unwritable(output.parent)
    if problem:
        return _fail(problem)
    from .worker.protocol import ImageJob, Job, Op, VectorJob, render_job

    body = preset.model_dump(mode="json")
    job: Job
    if vector is not None:
        job = VectorJob(
            op=Op.VECTOR,
            preset=body,
            target=args.target,
            time=args.time,
            format=vector,
            hidden=args.hidden,
            underlay=args.underlay,
        )
    elif image is not None:  # anything but the 8-bit PNG (render/image_formats.py)
        job = ImageJob(
            op=Op.IMAGE,
            preset=body,
            target=args.target,
            time=args.time,
            format=image,
            quality=args.quality,
        )
    else:
        job = render_job(body, args.target, args.time)
    try:
        pool = _pool(settings)
    except WorkerError as exc:
        return _fail(f"no render worker ({exc.kind}): {_one_line(exc.detail)}", 1)
    try:
        reply = pool.call(job)
    except WorkerError as exc:
        return _fail(f"render failed ({exc.kind}): {_one_line(exc.detail)}", 1)
    finally:
        pool.close()
    try:
        write_atomic(output, reply["png"] if vector is None and image is None else reply["data"])
    except OSError as exc:
        return _fail(f"cannot write {args.output}: {_why(exc)}", 1)
    if vector is not None:
        paths = ", ".join(f"{n} {k}" for k, n in reply["paths"].items())
        print(
            f"wrote {args.output} ({preset.width}x{preset.height}, {paths} paths, "
            f"export {reply['export_ms']:.1f} ms)"
        )
        return 0
    print(
        f"wrote {args.output} ({preset.width}x{preset.height}, render {reply['render_ms']:.1f} ms,"
        f" encode {reply['encode_ms']:.1f} ms)"
    )
    return 0


def _one_line(detail: object) -> str:
    """A worker error's detail (text, or a list of diagnostics) as one line."""
    if isinstance(detail, list):
        parts = []
        for item in detail:
            if isinstance(item, dict):
                where = item.get("file") or ".".join(str(p) for p in item.get("loc") or ())
                line = f":{item['line']}" if item.get("line") else ""
                parts.append(f"{where}{line}: {item.get('message') or item.get('msg')}")
            else:
                parts.append(str(item))
        detail = "; ".join(parts)
    return " ".join(str(detail).split())


def _backend(args: argparse.Namespace, settings: Settings):  # noqa: ANN202 - lazy imports
    """The batch backend the options name: the local worker pool, or Ray; each job under the
    batch deadline (TOONLAB_BATCH_DEADLINE_S), not the interactive one."""
    if args.backend == "ray":
        from .batch.ray_backend import RayBackend

        return RayBackend(
            settings, address=args.address, actors=args.workers, deadline=settings.batch_deadline_s
        )
    from .batch.local import LocalBackend

    return LocalBackend(settings, deadline=settings.batch_deadline_s)


def _start_backend(args: argparse.Namespace, settings: Settings):  # noqa: ANN202
    """The backend, started; or why it could not start, in one line."""
    from .worker.protocol import WorkerError

    try:
        return _backend(args, settings)
    except WorkerError as exc:
        return f"no render worker ({exc.kind}): {_one_line(exc.detail)}"


def _render_frames(args: argparse.Namespace, preset: Preset, settings: Settings) -> int:
    from .batch.animation import (
        FORMATS_TEXT,
        check_frames,
        frame_jobs,
        frame_names,
        frames_folder,
        output_format,
        sequence_format,
        write_animation,
    )
    from .batch.progress import Progress

    problem = check_frames(args.frames, args.fps, preset.width, preset.height)
    if problem:
        return _fail(problem)
    fmt = output_format(args.output)
    if fmt is None:
        return _fail(f"cannot write {args.output}: {FORMATS_TEXT}")
    still = sequence_format(args.output)
    if args.quality is not None:
        problem = _image_options_problem(args, still or "an animation")
        if problem:
            return _fail(f"{problem} (with --frames: a numbered sequence of them)")
    if fmt == "DIR":
        folder, pattern = frames_folder(args.output)
        problem = _unwritable(folder, frame_names(args.frames, pattern))
    else:
        problem = _unwritable(Path(args.output).parent)
    if problem:
        return _fail(problem)
    jobs = frame_jobs(preset.model_dump(mode="json"), args.frames, args.fps, args.target)
    backend = _start_backend(args, settings)
    if isinstance(backend, str):
        return _fail(backend, 1)
    try:
        results = backend.run(jobs, Progress(len(jobs), "frames "))
    finally:
        backend.close()
    bad = [r for r in results if not r.ok]
    for r in bad:
        print(f"{r.label}: {r.status} {r.kind}: {_one_line(r.message)}", file=sys.stderr)
    slow = _too_slow(bad)
    if bad and len(slow) == len(bad):
        return _fail(_slow_line(len(slow), len(jobs), "frames", settings) + "; nothing written", 3)
    if bad:
        return _fail(f"{len(bad)} of {len(jobs)} frames failed; nothing written", 1)
    try:
        written = write_animation(results, args.output, args.fps, args.quality)
    except OSError as exc:
        return _fail(f"cannot write {args.output}: {_why(exc)}; nothing written", 1)
    where = f"{len(written)} frames as {args.output}" if fmt == "DIR" else args.output
    print(
        f"wrote {where} ({args.frames} frames at {args.fps:g} fps, {preset.width}x{preset.height})"
    )
    return 0


def _too_slow(bad: list) -> list:  # batch Results
    """The failed jobs that failed only by running past the batch deadline."""
    return [r for r in bad if r.kind == "timeout"]


def _slow_line(slow: int, total: int, what: str, settings: Settings) -> str:
    """Exit status 3's message: jobs too slow for this renderer, not failures."""
    return (
        f"{slow} of {total} {what} too slow for this renderer (past the "
        f"{settings.batch_deadline_s:g} s batch deadline, TOONLAB_BATCH_DEADLINE_S)"
    )


def _add_backend_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="where jobs run: this machine's render worker (default) or a Ray cluster",
    )
    parser.add_argument(
        "--address",
        help="Ray cluster: 'auto' (one started with 'ray start') or ray://HOST:PORT; "
        "unset: start a Ray on this machine for the batch",
    )
    parser.add_argument(
        "--workers",
        type=int,
        help="Ray actors (default: one per GPU of the cluster, else one per CPU)",
    )


def _png_or_raise(result) -> bytes:  # noqa: ANN001 - a batch Result
    if result.png is None:
        raise RuntimeError(f"{result.status} {result.kind}: {result.message}")
    return result.png


def cmd_regress(args: argparse.Namespace) -> int:
    """Exit 0: all passed; 1: a preset failed, is missing or broke; 3: none of those, but a
    preset was too slow for this renderer (past TOONLAB_BATCH_DEADLINE_S)."""
    slow: list[str] = []
    code = _regress(args, slow)
    return 3 if code == 0 and slow else code


def _regress(args: argparse.Namespace, slow: list[str]) -> int:
    """The regression; the presets too slow for this renderer go into ``slow``."""
    from .config import get_settings
    from .preset_store import PresetStore
    from .regress import (
        GoldenFolderError,
        Regression,
        check_family,
        renderer_family,
        write_json,
        write_junit,
    )
    from .regress_report import write_html_report

    if args.add_baseline is not None and not args.update:
        return _fail("--add-baseline approves images: give it with --update")
    if args.add_baseline and (problem := check_family(args.add_baseline)):
        return _fail(problem)
    settings = get_settings()
    try:  # renderers.json read before anything renders: a broken one is named, and kept
        regression = Regression(settings.golden_dir, Path(args.report), renderer="")
    except GoldenFolderError as exc:
        return _fail(str(exc))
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
    from .batch.jobs import Job, Result
    from .batch.progress import Progress
    from .worker.protocol import render_job

    jobs = [Job(i, p.name, render_job(p.model_dump(mode="json"))) for i, p in enumerate(presets)]
    backend = _start_backend(args, settings)
    if isinstance(backend, str):
        return _fail(backend, 1)
    try:
        renderers = sorted({r for rs in backend.describe()["nodes"].values() for r in rs})
        renderer = renderers[0] if len(renderers) == 1 else " + ".join(renderers)
        family = None
        if args.add_baseline is not None:
            family = args.add_baseline or renderer_family(renderer)
            names = [p.name for p in presets]
            if not args.add_baseline and (own := regression.own_goldens(names, family)):
                return _fail(_own_goldens_line(own, family))  # nothing rendered or written
        results: list[Result] = backend.run(jobs, Progress(len(jobs), "regress "))
    finally:
        backend.close()
    regression.renderer = renderer
    outcomes = []
    try:  # a golden or report file that cannot be written ends the run, saying which and why
        for preset, result in zip(presets, results, strict=True):
            outcome = regression.check(
                preset,
                lambda _p, r=result: _png_or_raise(r),
                update=args.update,
                made=result,
                add_baseline=family,
            )
            outcomes.append(outcome)
    except OSError as exc:
        return _fail(f"cannot write {exc.filename or 'a golden or report file'}: {_why(exc)}", 1)
    retried = [r for r in results if r.retried_on]
    for r in retried:
        print(f"{r.label}: retried after losing {', '.join(r.retried_on)}; made on {r.node}")
    print(f"renderer now: {renderer}")
    col = max(len(o.name) for o in outcomes) + 2
    print(f"{'preset':<{col}} {'status':<8} {'differ':>8}  baseline: made by / message")
    for o in outcomes:
        made = f"{o.baseline or o.name}: {o.golden_renderer or '-'}"
        differ = f"{o.fraction:.3%}" if o.figures else "-"  # not compared: nothing to say
        print(f"{o.name:<{col}} {o.status:<8} {differ:>8}  {made}")
        if o.status not in ("passed", "updated"):
            print(f"{'':<{col}} {o.message}")
    bad = [o for o in outcomes if o.status in ("failed", "missing", "error")]
    slow.extend(o.name for o in outcomes if o.status == "slow")
    passed = sum(o.status == "passed" for o in outcomes)
    if slow:
        line = _slow_line(len(slow), len(outcomes), "presets", settings)
        print(f"{line}: {', '.join(slow)}")
    if not args.update:
        try:
            print(f"report: {write_html_report(outcomes, renderer, Path(args.report))}")
        except OSError as exc:
            return _fail(f"cannot write {exc.filename or args.report}: {_why(exc)}", 1)
    if family is not None:
        added = sum(o.status == "added" for o in outcomes)
        print(f"{added} baselines added for {family} ({renderer}); {passed} matched already")
    elif args.update:
        written = sum(o.status == "updated" for o in outcomes)  # not the slow or broken ones
        print(f"{written} of {len(outcomes)} goldens written by {renderer}")
    else:
        print(f"regress: {passed} passed, {len(bad)} failed")
    for path, write, kind in (
        (args.junit, lambda p: write_junit(outcomes, p), "JUnit"),
        (args.json, lambda p: write_json(outcomes, renderer, p), "JSON"),
    ):
        if not path:
            continue
        try:
            write(Path(path))
        except OSError as exc:
            return _fail(f"cannot write {path}: {_why(exc)}", 1)
        print(f"{kind} report: {path}")
    return 1 if bad or broken else 0


def _own_goldens_line(names: list[str], family: str) -> str:
    """Why ``--add-baseline`` with no family refuses the renderer that made these goldens."""
    more = f" (and {len(names) - 1} more)" if len(names) > 1 else ""
    return (
        f"the golden of {names[0]}{more} is already {family}'s (renderers.json): --add-baseline "
        "adds another renderer family's; to rebaseline the golden, run `toonlab regress "
        "--update` without it"
    )


def _read_preset_doc(ref: str, settings: Settings) -> dict:
    """A preset file, or the name of one in the presets folder, as JSON."""
    path = Path(ref)
    if not path.is_file() and (settings.presets_dir / f"{ref}.json").is_file():
        path = settings.presets_dir / f"{ref}.json"
    return json.loads(path.read_text(encoding="utf-8"))


def cmd_sweep(args: argparse.Namespace) -> int:
    from .atomic import StagedFiles
    from .batch.jobs import Job
    from .batch.progress import Progress
    from .batch.sheet import MAX_SHEET_PIXELS, compose, index, sheet_pixels
    from .batch.sweep import MAX_BATCH_CELLS, SweepError, build_axes, cli_axis_spec, make_cells
    from .config import get_settings
    from .preset import Preset
    from .render.png import encode_png
    from .worker.protocol import render_job

    settings = get_settings()
    preset = _read_preset(args.preset, args.size, settings)
    if isinstance(preset, str):
        return _fail(preset)
    base = preset.model_dump(mode="json")
    problem = _check_time(args.time)
    if problem:
        return _fail(problem)
    try:
        if not args.axes or len(args.axes) > 2:
            raise SweepError(["params"], "give one or two of --param / --entries")
        specs = [
            cli_axis_spec(text, i, entries=kind == "entries")
            for i, (kind, text) in enumerate(args.axes)
        ]
        axes = build_axes(base, specs, MAX_BATCH_CELLS)
        size = (base["size"][0], base["size"][1])
        grid = (len(axes[0].values), len(axes[1].values) if len(axes) == 2 else 1)
        if sheet_pixels(*grid, size) > MAX_SHEET_PIXELS:
            raise SweepError(
                ["params"],
                f"a sheet of {grid[0]}x{grid[1]} cells of {size[0]}x{size[1]} is more than "
                f"{MAX_SHEET_PIXELS // 2**20} M pixels: fewer cells or a smaller --size",
            )
        cells = make_cells(base, axes, MAX_BATCH_CELLS)
    except SweepError as exc:
        return _fail(f"bad sweep: {exc.msg}")
    for cell in cells:  # every cell within the limits, with the target, before any renders
        problem = _unrenderable(Preset.model_validate(cell.preset), args.target, settings)
        if problem:
            return _fail(f"bad sweep: cell {' '.join(cell.labels)}: {problem}")
    out = Path(args.output or f"sweep-{base['name']}")
    names = {c.index: f"cells/{c.index:03d}-r{c.row}-c{c.col}.png" for c in cells}
    problem = _unwritable(out / "cells", [Path(n).name for n in names.values()])
    problem = problem or _unwritable(out, ["sheet.png", "index.json"])
    if problem:
        return _fail(problem)
    jobs = [
        Job(c.index, " ".join(c.labels), render_job(c.preset, args.target, args.time))
        for c in cells
    ]
    backend = _start_backend(args, settings)
    if isinstance(backend, str):
        return _fail(backend, 1)
    try:
        made_by = backend.describe()
        results = backend.run(jobs, Progress(len(jobs), "sweep "))
    finally:
        backend.close()
    files = {r.index: names[r.index] for r in results if r.png is not None}
    record = index(base["name"], axes, cells, results, files, size)
    record["sheet"] = "sheet.png"
    record["backend"] = made_by
    # All of it or nothing: the files are staged and renamed together at the end.
    staged = StagedFiles()
    try:
        for result in results:
            if result.png is not None:
                staged.add(out / files[result.index], result.png)
        # Saved files: zlib level 6 (Pillow's default), worth its time for a file kept.
        staged.add(out / "sheet.png", encode_png(compose(axes, cells, results, size), 6))
        staged.add(out / "index.json", json.dumps(record, indent=2).encode())
        staged.commit()
    except OSError as exc:
        staged.discard()
        return _fail(f"cannot write into {out}: {_why(exc)}; nothing written", 1)
    bad = [r for r in results if not r.ok]
    for r in bad:
        print(f"cell {r.label}: {r.status} {r.kind}: {_one_line(r.message)}", file=sys.stderr)
    slow = _too_slow(bad)
    print(
        f"wrote {out}/sheet.png, {len(files)} cells and index.json "
        f"({len(bad) - len(slow)} failed, {len(slow)} too slow for this renderer)"
    )
    if slow:
        print(_slow_line(len(slow), len(jobs), "cells", settings), file=sys.stderr)
    return 1 if len(bad) > len(slow) else 3 if slow else 0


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
        try:
            Path(args.json).write_text(json.dumps(found, indent=2, default=str))
        except OSError as exc:
            return _fail(f"cannot write {args.json}: {_why(exc)}", 1)
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with its errors in one line (the usage is one -h away, not above the error)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: {message} (see {self.prog} -h)\n")


def build_parser() -> argparse.ArgumentParser:
    from .config import REPO_ROOT

    parser = _Parser(prog="toonlab", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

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

    render = sub.add_parser(
        "render",
        help="render a preset file to an image (PNG, JPEG, WebP, TIFF, OpenEXR), or its "
        "visible edges to SVG or PDF",
    )
    render.add_argument("preset", help="preset JSON file")
    render.add_argument(
        "-o",
        "--output",
        required=True,
        help="output file; its suffix is the format: .png, .jpg/.jpeg, .webp, .tif/.tiff, "
        ".exr (the target's stored values, float), or .svg / .pdf for the visible edges as "
        "vectors (with --frames: .webp, .gif, .apng, DIR/ or a numbered sequence such as "
        "DIR/ripple-%%04d.jpg)",
    )
    render.add_argument(
        "--quality",
        type=int,
        help=".jpg/.jpeg: 1..100 (default 90); .webp: lossy at this quality (default lossless)",
    )
    render.add_argument(
        "--depth",
        type=int,
        choices=(8, 16),
        default=8,
        help=".png bits per channel; 16 for --target normal or depth (the G-buffer's values)",
    )
    render.add_argument("--size", type=_parse_size, help="override the size, WIDTHxHEIGHT")
    render.add_argument("--target", default="final", help="render target (default final)")
    render.add_argument("--time", type=float, default=0.0, help="seconds, for animation")
    render.add_argument(
        "--frames",
        type=int,
        help="render N frames (frame k at time k/FPS) to -o .webp, .gif, .apng, DIR/ or "
        "DIR/NAME-%%04d.png|.jpg|.webp|.tif",
    )
    render.add_argument("--fps", type=float, default=24.0, help="frames per second (default 24)")
    render.add_argument(
        "--hidden", action="store_true", help=".svg/.pdf: also hidden edges, thin and dashed"
    )
    render.add_argument(
        "--underlay", action="store_true", help=".svg/.pdf: the shaded image under the strokes"
    )
    _add_backend_options(render)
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
        help="folder for index.html and each preset's actual, baseline and difference images",
    )
    regress.add_argument("--preset", action="append", help="only this preset (repeatable)")
    regress.add_argument(
        "--add-baseline",
        nargs="?",
        const="",
        metavar="FAMILY",
        help="with --update: approve this renderer's image as another baseline (NAME@FAMILY.png; "
        "FAMILY defaults to the renderer's first word) for each preset none of whose baselines "
        "matches; the golden stays",
    )
    regress.add_argument("--json", metavar="FILE", help="write every preset's outcome as JSON")
    _add_backend_options(regress)
    regress.set_defaults(func=cmd_regress)

    sweep = sub.add_parser(
        "sweep", help="render a preset over one or two parameters into a contact sheet"
    )
    sweep.add_argument("preset", help="preset JSON file, or the name of one in presets/")
    sweep.add_argument(
        "--param",
        dest="axes",
        action="append",
        type=lambda t: ("param", t),
        metavar="PATH=FROM:TO:STEPS",
        help="a JSON path and its values: FROM:TO:STEPS or [v1,v2,...] (one or two axes)",
    )
    sweep.add_argument(
        "--entries",
        dest="axes",
        action="append",
        type=lambda t: ("entries", t),
        metavar="PATH=@FILE.json",
        help="whole technique entries, e.g. edges=@silhouettes.json (a JSON list)",
    )
    sweep.add_argument("-o", "--output", help="output folder (default sweep-NAME)")
    sweep.add_argument(
        "--size", type=_parse_size, default=(192, 192), help="cell size (default 192x192)"
    )
    sweep.add_argument("--target", default="final", help="render target (default final)")
    sweep.add_argument("--time", type=float, default=0.0, help="seconds, for animation")
    _add_backend_options(sweep)
    sweep.set_defaults(func=cmd_sweep)

    gl = sub.add_parser("gl", help="list the EGL devices and their renderers")
    gl.add_argument("--json", metavar="FILE", help="also write them, with their limits, as JSON")
    gl.add_argument("--max-devices", type=int, default=16, help=argparse.SUPPRESS)
    gl.set_defaults(func=cmd_gl)
    return parser


def main(argv: list[str] | None = None) -> int:
    if (sys.argv[1:] if argv is None else argv)[:1] == ["serve"]:
        from . import startup_gc

        startup_gc.pause()  # until the app is made (server/startup_gc.py)
        from .start_marks import mark
        from .worker.fork_server import start_fork_server

        mark("web: cli main")

        start_fork_server()  # its imports run beside this process's (server/worker/fork_server.py)
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return _fail("interrupted; nothing written", 130)
    except OSError as exc:  # a report, a golden, gl --json: the words, not a traceback
        if exc.errno not in WRITE_ERRNOS:
            raise
        where = f"cannot write {exc.filename}" if exc.filename else "a write failed"
        return _fail(f"{where}: {_why(exc)}", 1)
    except ValueError as exc:  # pydantic's ValidationError of a TOONLAB_* variable
        if getattr(exc, "title", None) != "Settings":
            raise
        return _fail(_setting_problem(exc.errors()))  # type: ignore[attr-defined]


def _setting_problem(errors: list[dict]) -> str:
    """A settings variable that cannot be used, named as it is set, in the validator's words."""
    from .config import ENV_PREFIX
    from .preset import plain_message

    first = errors[0]
    name = ENV_PREFIX + "_".join(str(p) for p in first.get("loc") or ("settings",)).upper()
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return f"{name}: {plain_message(str(first.get('msg', 'invalid')))}{more}"


if __name__ == "__main__":
    raise SystemExit(main())
