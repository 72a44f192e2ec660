"""Camera shader packs: SAPIEN's own, and its minimal shading rendered in one pass.

SAPIEN's ``minimal`` pack renders every picture in two passes. A G-buffer pass shades each
pixel and writes its colour plus a position/segmentation target; a composite pass then mixes
that colour over the environment map where nothing was drawn. ``World.render`` paints the
empty background itself, so for us the composite pass only copies. ``minimal_one_pass`` is
SAPIEN's minimal G-buffer shader, read from the installed package at run time, with its colour
output renamed to the picture's ``Color`` target and the position/segmentation output
dropped: the same frames, bit for bit (tests/test_sim_env.py), with one pass and one render
target less (README, "Speed").

It also leaves out the image-based lighting (diffuse and specular IBL), which samples the
environment map: the world sets none, so it samples SAPIEN's default black cubemap and adds
zero to every pixel (the test above compares the frames bit for bit). Without it the shader no
longer reads the BRDF lookup table, which SAPIEN otherwise computes on each process's first
picture: 7-8 s of one core under lavapipe, plus about a fifth of each picture's time
(docs/notebook.md, 2026-12-16: the first picture's 8 seconds).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from pathlib import Path

import sapien

from homing.errors import SimError

ONE_PASS = "minimal_one_pass"
_COLOUR_RAW, _COLOUR, _AUX = "outColorRaw", "outColor", "outPositionSegmentation"
_LUT = "uniform sampler2D samplerBRDFLUT;"
_IBL = """  color += diffuseIBL(diffuseAlbedo, wnormal);
  color += specularIBL(fresnel, roughness,
                       wnormal,
                       mat3(cameraBuffer.viewMatrixInverse) * camDir);
"""
_LUT_READ = "texture(samplerBRDFLUT, vec2(roughness, dotNV)).xy"


def shader_dir(name: str) -> str:
    """What ``sapien.render.set_camera_shader_dir`` takes for a ``world.camera.shader`` name."""
    return str(_one_pass_pack()) if name == ONE_PASS else name


def one_pass_gbuffer(minimal_gbuffer: str) -> str:
    """SAPIEN's minimal G-buffer fragment shader, made to write the final colour itself,
    without the image-based lighting (zero: no environment map) and so without the BRDF table.

    Checks that the text has the parts it changes (two outputs declared once and written once
    each, the IBL lines, one table declared and read once), so a SAPIEN with another minimal
    shader stops with a clear error instead of other frames."""
    lines = minimal_gbuffer.splitlines(keepends=True)
    aux = [line for line in lines if _AUX in line]
    lut = [line for line in lines if _LUT in line]
    expected = (
        len(aux) == 2
        and minimal_gbuffer.count(_COLOUR_RAW) == 2
        and _COLOUR + ";" not in minimal_gbuffer
        and minimal_gbuffer.count(_IBL) == 1
        and len(lut) == 1
        and minimal_gbuffer.count("samplerBRDFLUT") == 2
        and minimal_gbuffer.count(_LUT_READ) == 1
    )
    if not expected:
        raise SimError(
            f"sapien {sapien.__version__}'s minimal shader is not the one "
            f"'{ONE_PASS}' was written for (sapien 3.0.3); set world.camera.shader: minimal"
        )
    kept = "".join(line for line in lines if _AUX not in line and _LUT not in line)
    # The specular term's function stays (unused, it needs a value for the table it read).
    kept = kept.replace(_IBL, "").replace(_LUT_READ, "vec2(0.0)")
    return kept.replace(_COLOUR_RAW, _COLOUR)


def _one_pass_pack() -> Path:
    """Write the one-pass pack once per machine (per user, per shader text) and return it."""
    sapien_shaders = Path(sapien.__file__).parent / "vulkan_shader"
    minimal = sapien_shaders / "minimal"
    frag = one_pass_gbuffer((minimal / "gbuffer.frag").read_text())
    key = hashlib.sha256(frag.encode()).hexdigest()[:16]
    root = Path(tempfile.gettempdir()) / f"homing-shaders-{os.getuid()}" / key
    pack = root / ONE_PASS
    if (pack / "gbuffer.frag").exists():
        return pack
    # Build beside the final place and rename: worker processes may race to write it.
    root.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=root.parent, prefix=f".{key}-"))
    shutil.copytree(sapien_shaders / "common", tmp / "common")  # the '../common' includes
    (tmp / ONE_PASS).mkdir()
    for name in ("gbuffer.vert", "shadow.vert"):
        shutil.copy(minimal / name, tmp / ONE_PASS / name)
    (tmp / ONE_PASS / "gbuffer.frag").write_text(frag)
    try:
        os.rename(tmp, root)
    except OSError:  # another process got there first; its pack is the same text
        shutil.rmtree(tmp, ignore_errors=True)
    return pack
