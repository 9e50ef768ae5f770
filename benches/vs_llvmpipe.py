#!/usr/bin/env python3
"""octomarch against Mesa's llvmpipe (the CPU shader JIT a user already has) on the article's Part 6,
side by side in one run: the GLSL of benches/glsl/part6.glsl through moderngl on llvmpipe, and
`octomarch bench part6 --backends simd`, alternated for several rounds; medians of each, and the PSNR
between the two pictures (the same image, not just the same time).

Needs Debian's libegl1 libegl-mesa0 libgl1-mesa-dri, and numpy, pillow, moderngl in the Python that runs it:
  python3 -m venv /tmp/gl && /tmp/gl/bin/pip install numpy pillow moderngl
  cargo build --release && /tmp/gl/bin/python benches/vs_llvmpipe.py --size 1920x1080 --rounds 3
Prints one JSON line per size.
"""
import argparse, json, os, statistics, subprocess, tempfile, time
import moderngl, numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
VS = "#version 330\nin vec2 pos; void main() { gl_Position = vec4(pos, 0.0, 1.0); }"
HEAD = "#version 330\nuniform vec3 iResolution; uniform float iTime;\nout vec4 outColor;\n"
TAIL = "\nvoid main() { vec4 c = vec4(0.0); mainImage(c, gl_FragCoord.xy); outColor = c; }"


def llvmpipe(ctx, src, w, h, t, repeat):
    prog = ctx.program(vertex_shader=VS, fragment_shader=HEAD + src + TAIL)
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], dtype="f4").tobytes())
    vao = ctx.simple_vertex_array(prog, vbo, "pos")
    fbo = ctx.framebuffer(color_attachments=[ctx.texture((w, h), 4)])
    prog["iResolution"].value = (w, h, 1.0)
    if "iTime" in prog:
        prog["iTime"].value = t
    fbo.use()
    vao.render(moderngl.TRIANGLES)  # compile and warm up
    ctx.finish()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        vao.render(moderngl.TRIANGLES)
        ctx.finish()
        times.append((time.perf_counter() - t0) * 1000)
    img = np.frombuffer(fbo.read(components=3), dtype=np.uint8).reshape(h, w, 3)[::-1]
    return statistics.median(times), img


def octomarch(exe, size, t, frames):
    out = subprocess.run([exe, "bench", "part6", "--size", size, "--time", str(t), "--frames", str(frames),
                          "--backends", "simd", "--json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)["results"][0]["ms_median"]


def psnr(a, b):
    se = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return float("inf") if se == 0 else 10 * np.log10(255.0 ** 2 / se)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", action="append", default=[])
    ap.add_argument("--time", type=float, default=3.44)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--exe", default=os.path.join(HERE, "..", "target", "release", "octomarch"))
    a = ap.parse_args()
    src = open(os.path.join(HERE, "glsl", "part6.glsl")).read()
    ctx = moderngl.create_standalone_context(backend="egl")
    for size in a.size or ["1280x720", "1920x1080"]:
        w, h = map(int, size.lower().split("x"))
        gl_ms, om_ms = [], []
        for _ in range(a.rounds):
            ms, img = llvmpipe(ctx, src, w, h, a.time, 3)
            gl_ms.append(ms)
            om_ms.append(octomarch(a.exe, size, a.time, 5))
        with tempfile.TemporaryDirectory() as d:
            png = os.path.join(d, "o.png")
            subprocess.run([a.exe, "render", "part6", "--size", size, "--time", str(a.time), "-o", png],
                           capture_output=True, check=True)
            ours = np.asarray(Image.open(png).convert("RGB"))
        print(json.dumps({"size": size, "time": a.time, "rounds": a.rounds,
                          "llvmpipe_ms_median": statistics.median(gl_ms), "llvmpipe_ms": gl_ms,
                          "octomarch_ms_median": statistics.median(om_ms), "octomarch_ms": om_ms,
                          "ratio": statistics.median(gl_ms) / statistics.median(om_ms),
                          "psnr_db": psnr(img, ours), "renderer": ctx.info["GL_RENDERER"]}), flush=True)


if __name__ == "__main__":
    main()
