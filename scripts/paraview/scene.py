"""Scenes for `pvbatch --symmetric` (every rank runs this script): renders each for a few frames
in a view of its own, records ParaView's own IceT timers on every rank, and saves each last
frame as a PNG.

    pvbatch --symmetric scene.py --scenes volume,surface --size N --frames F --out DIR

volume:  the Wavelet's scalar field, volume rendered (ParaView composites it in visibility order:
         ICET_COMPOSITE_MODE_BLEND, RGBA_UBYTE, ordered); the view moves a little every frame.
surface: two contours of it coloured by elevation and clipped to a corner, so that some ranks
         hold nothing (ICET_COMPOSITE_MODE_Z_BUFFER, float depth).

Writes DIR/<scene>.timers.<rank>.json (a list of frames, each {"COMPOSITE": s, "RENDER": s, ...},
the first frame left out) and, on rank 0, DIR/<scene>.png (a black background, no alpha). One
process renders every scene: pvbatch's start-up costs more than a small scene's frames.
"""
import argparse
import json
import os

from paraview import servermanager
from paraview.simple import (Clip, ColorBy, Contour, CreateRenderView, Elevation, Render, SaveScreenshot, Show,
                             Wavelet)
from vtkmodules.vtkCommonSystem import vtkTimerLog

TIMERS = ["COMPOSITE", "RENDER", "BLEND", "COMPRESS", "COLLECT", "BUFFER_READ", "BUFFER_WRITE"]


def build(scene, view):
    wavelet = Wavelet()
    wavelet.WholeExtent = [-31, 32, -31, 32, -31, 32]
    if scene == "volume":
        shown = Show(wavelet, view)
        shown.SetRepresentationType("Volume")
        ColorBy(shown, ("POINTS", "RTData"))
        return
    contours = Contour(Input=wavelet, ContourBy=["POINTS", "RTData"], Isosurfaces=[130.0, 200.0])
    clipped = Clip(Input=contours)
    clipped.ClipType = "Plane"
    clipped.ClipType.Origin = [12, 12, 12]
    clipped.ClipType.Normal = [1, 1, 1]
    clipped.Invert = 0
    coloured = Elevation(Input=clipped, LowPoint=[-30, -30, -30], HighPoint=[30, 30, 30])
    shown = Show(coloured, view)
    ColorBy(shown, ("POINTS", "Elevation"))


def render(scene, size, frames, out, rank):
    view = CreateRenderView()
    view.ViewSize = [size, size]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0, 0, 0]
    build(scene, view)
    view.CameraFocalPoint = [0, 0, 0]
    view.CameraViewUp = [0, 1, 0]
    vtkTimerLog.SetLogging(1)
    timed = []
    for frame in range(frames + 1):
        view.CameraPosition = [90, 70, 110 + 2 * frame]
        vtkTimerLog.ResetLog()
        Render(view)
        if frame == 0:
            continue  # the first frame builds the pipeline and the compositor's buffers
        times = {}
        for i in range(vtkTimerLog.GetNumberOfEvents()):
            name = vtkTimerLog.GetEventString(i)
            if name.startswith("ICET_") and name.endswith("_TIME"):
                key = name[len("ICET_"):-len("_TIME")]
                times[key] = times.get(key, 0.0) + vtkTimerLog.GetEventWallTime(i)
        timed.append({k: times.get(k, 0.0) for k in TIMERS})
    with open(os.path.join(out, f"{scene}.timers.{rank}.json"), "w") as f:
        json.dump(timed, f)
    image = os.path.join(out, f"{scene}.png" if rank == 0 else f"{scene}.{rank}.png")
    SaveScreenshot(image, view, ImageResolution=[size, size])


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--scenes", default="volume,surface")
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--frames", type=int, default=3)
    p.add_argument("--out", required=True)
    a = p.parse_args()
    rank = servermanager.vtkProcessModule.GetProcessModule().GetPartitionId()
    for scene in a.scenes.split(","):
        if scene not in ("volume", "surface"):
            raise SystemExit(f"scene.py: unknown scene '{scene}' (volume, surface)")
        render(scene, a.size, a.frames, a.out, rank)


main()
