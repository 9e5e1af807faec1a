"""A post pass counts toward the render's deadline: a deliberately slow post shader (an
override of post/sepia.frag, the scene pass untouched) gets the render a 504 through the real
worker pool, the worker is replaced, and the next render works."""

from __future__ import annotations

from server.config import REPO_ROOT

from .helpers import preset

# Real work in nested loops; llvmpipe bounds loop time per frame (see tests/test_worker.py),
# so the frame is made large enough to need far longer than the deadline (measured here:
# 15 s at 512², the deadline 2 s).
SLOW = """
    vec4 c = source_at(v_pixel);
    for (int i = 0; i < 60000; ++i)
        for (int j = 0; j < 60000; ++j)
            c.r += sin(c.g * float(j)) * 1e-9;
    frag_color = sepia_effect(c, u_amount, u_ceiling);
"""
LINE = "    frag_color = sepia_effect(source_at(v_pixel), u_amount, u_ceiling);\n"


def slow_sepia() -> dict[str, str]:
    source = (REPO_ROOT / "shaders" / "post" / "sepia.frag").read_text()
    assert LINE in source
    return {"post/sepia.frag": source.replace(LINE, SLOW)}


def test_a_slow_post_pass_gets_504_and_the_next_render_works(fast_client):
    body = preset(size=[512, 512], post=[{"technique": "sepia"}]).model_dump(mode="json")
    before = fast_client.get("/healthz").json()
    r = fast_client.post("/api/render", json={**body, "shaders": slow_sepia()})
    assert r.status_code == 504
    detail = r.json()["detail"]
    assert detail["error"] == "timeout"
    assert "deadline" in detail["message"] and "replaced" in detail["message"]
    after = fast_client.get("/healthz").json()
    assert after["replacements"] == before["replacements"] + 1
    ok = fast_client.post("/api/render", json=body)  # the same chain, unedited
    assert ok.status_code == 200 and ok.headers["content-type"] == "image/png"
