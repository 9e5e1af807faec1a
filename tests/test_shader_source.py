"""Shader assembly: includes, defines, cycles, and errors mapped back to the user's lines."""

from __future__ import annotations

import pytest

from server.render.gpu_cache import GpuCache
from server.render.plan import ProgramSpec
from server.render.shader_errors import ShaderBuildError, parse_log
from server.render.shader_source import (
    AssembledSource,
    ShaderFiles,
    SourceError,
    assemble,
    check_shader_path,
)

VERT = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n"


def files(tmp_path, sources: dict[str, str], overrides=None) -> ShaderFiles:
    for name, text in sources.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return ShaderFiles(tmp_path, overrides)


def test_include_defines_and_version_first(tmp_path):
    fs = files(
        tmp_path,
        {
            "a.frag": '#version 330 core\n#include "lib/b.glsl"\nout vec4 c;\n'
            "void main() { c = vec4(B); }\n",
            "lib/b.glsl": "#version 330 core\n#define B 0.5\n",
        },
    )
    src = assemble(fs, "a.frag", "fragment", {"MAX_LIGHTS": 4, "FLAG": True})
    lines = src.text.splitlines()
    assert lines[0] == "#version 330 core"
    assert "#define MAX_LIGHTS 4" in lines and "#define FLAG 1" in lines
    assert "#define B 0.5" in lines
    # The included file's own #version line is dropped.
    assert src.text.count("#version") == 1
    assert src.files == ("a.frag", "lib/b.glsl")


def test_each_file_included_once(tmp_path):
    fs = files(
        tmp_path,
        {
            "a.frag": '#version 330 core\n#include "lib/x.glsl"\n#include "lib/y.glsl"\n',
            "lib/x.glsl": '#include "lib/y.glsl"\nfloat x;\n',
            "lib/y.glsl": "float y;\n",
        },
    )
    assert assemble(fs, "a.frag", "fragment").text.count("float y;") == 1


def test_listed_libraries_are_included_at_the_pragma(tmp_path):
    fs = files(
        tmp_path,
        {
            "a.frag": "#version 330 core\n#extension GL_X : enable\nfloat before;\n"
            "#pragma libraries\nfloat after;\n",
            "lib/x.glsl": "#version 330 core\nfloat x;\n",
            "lib/y.glsl": '#include "lib/x.glsl"\nfloat y;\n',
        },
    )
    src = assemble(fs, "a.frag", "fragment", libraries=("lib/y.glsl", "lib/x.glsl"))
    lines = src.text.splitlines()
    order = [lines.index(t) for t in ("#extension GL_X : enable", "float before;", "float x;",
                                      "float y;", "float after;")]  # fmt: skip
    assert order == sorted(order)  # at the pragma, after what precedes it
    assert src.text.count("float x;") == 1 and "#pragma libraries" not in src.text
    assert src.files == ("a.frag", "lib/y.glsl", "lib/x.glsl")
    # Without libraries the pragma line is blank; without the pragma nothing is added.
    assert "float y;" not in assemble(fs, "a.frag", "fragment").text
    missing = assemble(fs, "lib/x.glsl", "fragment", libraries=("lib/y.glsl",))
    assert "float y;" not in missing.text


def test_cycle_is_reported_with_the_chain(tmp_path):
    fs = files(
        tmp_path,
        {
            "a.frag": '#version 330 core\n#include "lib/x.glsl"\n',
            "lib/x.glsl": '#include "lib/y.glsl"\n',
            "lib/y.glsl": 'float y;\n#include "lib/x.glsl"\n',
        },
    )
    with pytest.raises(SourceError) as info:
        assemble(fs, "a.frag", "fragment")
    err = info.value
    assert (err.file, err.line) == ("lib/y.glsl", 2)
    assert "a.frag -> lib/x.glsl -> lib/y.glsl -> lib/x.glsl" in err.message


def test_missing_include_and_missing_version(tmp_path):
    fs = files(
        tmp_path,
        {"a.frag": '#version 330 core\n\n#include "lib/nope.glsl"\n', "b.frag": "void main() {}\n"},
    )
    with pytest.raises(SourceError) as info:
        assemble(fs, "a.frag", "fragment")
    assert (info.value.file, info.value.line) == ("a.frag", 3)
    assert "not found" in info.value.message
    with pytest.raises(SourceError, match="#version"):
        assemble(fs, "b.frag", "fragment")


@pytest.mark.parametrize(
    "bad",
    ["../x.glsl", "/etc/passwd", "lib/../../x.glsl", "a.txt", "lib//x.glsl", "lib\\x.glsl", ""],
)
def test_shader_paths_are_confined(bad):
    with pytest.raises(ValueError):
        check_shader_path(bad)


def test_overrides_win_and_can_add_files(tmp_path):
    fs = files(
        tmp_path,
        {"a.frag": "#version 330 core\nfloat disk;\n"},
        {"a.frag": '#version 330 core\n#include "lib/new.glsl"\n', "lib/new.glsl": "float mine;\n"},
    )
    text = assemble(fs, "a.frag", "fragment").text
    assert "float mine;" in text and "disk" not in text


def test_compile_error_points_at_user_file_and_line(tmp_path, gl_ctx):
    fs = files(
        tmp_path,
        {
            "v.vert": VERT,
            "f.frag": '#version 330 core\n#include "lib/helper.glsl"\nout vec4 c;\n'
            "void main() {\n  c = vec4(helper(), 1.0) + oops_main;\n}\n",
            "lib/helper.glsl": "#version 330 core\n// helper\nvec3 helper() {\n"
            "  return vec3(oops_lib);\n}\n",
        },
    )
    cache = GpuCache(gl_ctx)
    with pytest.raises(ShaderBuildError) as info:
        cache.program(ProgramSpec("v.vert", "f.frag", defines=(("A", "1"), ("B", "2"))), fs)
    where = {(e.file, e.line, e.stage) for e in info.value.errors}
    assert ("lib/helper.glsl", 4, "fragment") in where
    assert ("f.frag", 5, "fragment") in where
    messages = " ".join(e.message for e in info.value.errors)
    assert "oops_lib" in messages and "oops_main" in messages


def test_vertex_stage_errors_are_tagged_vertex(tmp_path, gl_ctx):
    fs = files(
        tmp_path,
        {
            "v.vert": "#version 330 core\nvoid main() {\n  gl_Position = vec4(0) \n}\n",
            "f.frag": "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1); }\n",
        },
    )
    with pytest.raises(ShaderBuildError) as info:
        GpuCache(gl_ctx).program(ProgramSpec("v.vert", "f.frag"), fs)
    err = info.value.errors[0]
    assert (err.file, err.stage) == ("v.vert", "vertex")
    assert err.line in (3, 4)  # the missing ';' is reported where the parser notices it


def test_link_error_has_stage_link(tmp_path, gl_ctx):
    fs = files(
        tmp_path,
        {
            "v.vert": "#version 330 core\nout vec3 q;\n"
            "void main() { q = vec3(0); gl_Position = vec4(0); }\n",
            "f.frag": "#version 330 core\nin vec4 q;\nout vec4 c;\nvoid main() { c = q; }\n",
        },
    )
    with pytest.raises(ShaderBuildError) as info:
        GpuCache(gl_ctx).program(ProgramSpec("v.vert", "f.frag"), fs)
    assert info.value.errors[0].stage == "link"
    assert "q" in info.value.errors[0].message


def test_parse_other_driver_formats():
    src = AssembledSource("", ("main.frag", "lib/x.glsl"))
    nvidia = 'fragment_shader\n===============\n0(100007) : error C1008: undefined variable "k"\n'
    amd = "fragment_shader\n===\nERROR: 0:12: 'k' : undeclared identifier\n"
    [e1] = parse_log(nvidia, {"fragment": src})
    [e2] = parse_log(amd, {"fragment": src})
    assert (e1.file, e1.line, e1.stage) == ("lib/x.glsl", 7, "fragment")
    assert (e2.file, e2.line) == ("main.frag", 12)
