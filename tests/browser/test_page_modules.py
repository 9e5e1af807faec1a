"""The page's pure modules, run in the browser itself: annotation parsing, camera math."""

from __future__ import annotations

from .pageutil import open_app


def test_uniform_annotations_become_schemas(page, server) -> None:
    open_app(page, server)
    result = page.evaluate(
        """async () => {
          const m = await import('/js/uniform-annotations.js');
          const src = [
            'uniform float u_wobble; // @range 0 1 0.5 wobble amount',
            'uniform float u_speed = 2.0; // @range 0 10',
            'uniform int u_bands; // @range 1 8 3 @step 1',
            'uniform bool u_flip; // @toggle true',
            'uniform vec3 u_tint; // @color #ff8000',
            'uniform vec2 u_off; // @vec 0.1 -0.2',
            'uniform float u_plain;',
            'uniform sampler2D u_tex; // @range 0 1',
            '// uniform float u_commented; // @range 0 1',
          ].join('\\n');
          const list = m.parseUniforms(src, 'x.frag');
          const by = Object.fromEntries(list.map((u) => [u.name, m.uniformSchema(u)]));
          const users = m.userUniforms({ 'x.frag': src }, { 'x.frag': 'uniform float u_plain;' });
          return { names: list.map((u) => u.name), by, users: users.map((u) => u.name),
                   note: list[0].note };
        }"""
    )
    assert result["names"] == [
        "u_wobble",
        "u_speed",
        "u_bands",
        "u_flip",
        "u_tint",
        "u_off",
        "u_plain",
    ]
    by = result["by"]
    assert by["u_wobble"]["minimum"] == 0 and by["u_wobble"]["maximum"] == 1
    assert by["u_wobble"]["default"] == 0.5
    assert by["u_speed"]["default"] == 2.0
    assert by["u_bands"]["type"] == "integer" and by["u_bands"]["default"] == 3
    assert by["u_flip"] == {**by["u_flip"], "type": "boolean", "default": True}
    assert by["u_tint"]["format"] == "color" and by["u_tint"]["default"] == [1, 0.502, 0]
    assert by["u_off"]["default"] == [0.1, -0.2] and len(by["u_off"]["prefixItems"]) == 2
    assert result["note"] == "wobble amount"
    # u_plain is on disk unannotated: a technique may set it, so no control.
    assert "u_plain" not in result["users"] and "u_wobble" in result["users"]


def test_camera_math_orbits_pans_zooms_and_places_the_light(page, server) -> None:
    open_app(page, server)
    r = page.evaluate(
        """async () => {
          const c = await import('/js/camera.js');
          const cam = { type: 'perspective', eye: [0, 1, 4], target: [0, 0, 0], up: [0, 1, 0],
                        fov: 40, near: 0.05, far: 50 };
          const len = (v) => Math.hypot(...v);
          const o = c.orbit(cam, 0.7, 0.3);
          const p = c.pan(cam, 100, 0, 512);
          const z = c.zoom(cam, 2);
          const top = c.orbit(cam, 0, 10);  // far past the pole: stops just short of it
          const trips = [[0.2, 0.3], [-0.5, 0.1], [1.4, 0.2], [0, -1.7]].map(([x, y]) => {
            const d = c.lightFromPoint(cam, x, y);
            const q = c.pointFromLight(cam, d);
            return [x, y, q.x, q.y, q.behind, len(d)];
          });
          return { od: len(o.eye), d: len(cam.eye), pe: p.eye, pt: p.target, zd: len(z.eye),
                   top: top.eye, topAngle: Math.acos(top.eye[1] / len(top.eye)),
                   center: c.lightFromPoint(cam, 0, 0), trips };
        }"""
    )
    assert abs(r["od"] - r["d"]) < 1e-3
    assert r["pt"][0] < 0 and abs(r["pe"][0] - r["pt"][0]) < 1e-6  # drag right: the view moves left
    assert abs(r["zd"] - 2 * r["d"]) < 1e-3
    assert 0.015 < r["topAngle"] < 0.025 and abs(r["top"][2]) > 0  # 0.02 rad from up, not over
    d = (0.0, 1 / 17**0.5, 4 / 17**0.5)  # toward the eye
    assert all(abs(a - b) < 1e-4 for a, b in zip(r["center"], d, strict=True))
    for x, y, qx, qy, behind, length in r["trips"]:
        assert abs(qx - x) < 1e-3 and abs(qy - y) < 1e-3
        assert behind == (x * x + y * y > 1)
        assert abs(length - 1) < 1e-4
