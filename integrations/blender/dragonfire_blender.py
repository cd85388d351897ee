"""dragonfire in Blender (3.4 or later): a PLY sequence as a point cloud that
keeps every attribute, a VDB sequence as a volume with a blackbody material,
and a headless render.

As a script (what the tests run):

    blender -b -P integrations/blender/dragonfire_blender.py -- OUT \
        [--scene SCENE.json] [--frames A-B] [--render PATTERN] \
        [--resolution W H] [--samples N] [--save FILE.blend]

OUT is a dragonfire output folder: particles/particles.NNNN.ply (from
`simulate --particles`) and volumes/fire.NNNN.vdb (from `--volumes`), either
or both. --scene takes the camera from the dragonfire scene; --render writes
each frame of --frames through Cycles to PATTERN (Blender's '#' digits).

As an add-on (Edit > Preferences > Add-ons > Install this file): File >
Import > dragonfire output folder.

dragonfire is Y-up and Blender Z-up: both objects are turned +90 degrees
about X, so their attributes (velocity included) stay in dragonfire's frame.
The PLY reader below is plain Python (Blender's own Python has no numpy), so
it can be used and tested outside Blender too.
"""

from __future__ import annotations

import math
import os
import re
import struct
import sys

bl_info = {
    "name": "dragonfire",
    "author": "dragonfire",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > dragonfire output folder",
    "description": "Imports dragonfire's PLY particle and VDB volume sequences",
    "category": "Import-Export",
}

PLY_TYPES = {
    "char": "b", "int8": "b", "uchar": "B", "uint8": "B", "short": "h", "int16": "h", "ushort": "H",
    "uint16": "H", "int": "i", "int32": "i", "uint": "I", "uint32": "I", "float": "f", "float32": "f",
    "double": "d", "float64": "d",
}


class PlyError(ValueError):
    """A file that is not a binary little-endian PLY of one vertex element."""


def read_ply(path):
    """(comments, {property: list of values}) of a binary little-endian PLY
    whose only element is `vertex` with scalar properties, in file order."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        raise PlyError(f"{path}: not a PLY file (expected 'ply' ... 'end_header')")
    comments, names, codes, count = [], [], [], None
    for line in data[4:end].decode("ascii", "replace").splitlines():
        words = line.split()
        if not words:
            continue
        if words[0] == "format" and words[1:2] != ["binary_little_endian"]:
            raise PlyError(f"{path}: format {' '.join(words[1:])} (expected binary_little_endian 1.0)")
        if words[0] == "comment":
            comments.append(line[len("comment "):])
        elif words[0] == "element":
            if words[1] != "vertex" or count is not None:
                raise PlyError(f"{path}: element {words[1]} (expected one vertex element)")
            count = int(words[2])
        elif words[0] == "property":
            if len(words) != 3 or words[1] not in PLY_TYPES:
                raise PlyError(f"{path}: property '{line}' (expected a scalar property)")
            codes.append(PLY_TYPES[words[1]])
            names.append(words[2])
    layout = struct.Struct("<" + "".join(codes))
    body = data[end + len(b"end_header\n"):]
    if count is None or len(body) < layout.size * count:
        raise PlyError(f"{path}: {len(body)} bytes of vertices (expected {count} x {layout.size})")
    columns = {name: [] for name in names}
    lists = [columns[name] for name in names]
    for row in layout.iter_unpack(body[: layout.size * count]):
        for column, value in zip(lists, row):
            column.append(value)
    return comments, columns


FRAME = re.compile(r"\.(\d+)\.(ply|vdb)$")


def numbered_files(folder, extension):
    """{frame: path} of the NAME.NNNN.extension files in folder."""
    files = {}
    if os.path.isdir(folder):
        for name in os.listdir(folder):
            match = FRAME.search(name)
            if match and match.group(2) == extension:
                files[int(match.group(1))] = os.path.join(folder, name)
    return files


# Blender ----------------------------------------------------------------------

try:
    import bpy
    from bpy.app.handlers import persistent
except ImportError:  # outside Blender: the reader above still works
    bpy = None

    def persistent(function):
        return function

Y_UP_TO_Z_UP = (math.pi / 2.0, 0.0, 0.0)


def signed32(value):
    """A uint32 in Blender's int32 attributes (puff splines have the top bit)."""
    return value - (1 << 32) if value >= (1 << 31) else value


def particle_mesh(name, columns):
    """A mesh with one vertex per particle and every PLY property as a point
    attribute, plus `velocity` (vx vy vz) and `Col` (red green blue)."""
    mesh = bpy.data.meshes.new(name)
    count = len(columns.get("x", []))
    mesh.vertices.add(count)
    co = [0.0] * (3 * count)
    co[0::3], co[1::3], co[2::3] = columns["x"], columns["y"], columns["z"]
    mesh.vertices.foreach_set("co", co)
    for prop, values in columns.items():
        if prop in ("x", "y", "z"):
            continue
        is_int = bool(values) and isinstance(values[0], int)
        attribute = mesh.attributes.new(name=prop, type="INT" if is_int else "FLOAT", domain="POINT")
        attribute.data.foreach_set("value", [signed32(v) for v in values] if is_int else values)
    if all(k in columns for k in ("vx", "vy", "vz")):
        velocity = [0.0] * (3 * count)
        velocity[0::3], velocity[1::3], velocity[2::3] = columns["vx"], columns["vy"], columns["vz"]
        mesh.attributes.new(name="velocity", type="FLOAT_VECTOR", domain="POINT").data.foreach_set("vector", velocity)
    if all(k in columns for k in ("red", "green", "blue")):
        color = [1.0] * (4 * count)
        color[0::4], color[1::4], color[2::4] = columns["red"], columns["green"], columns["blue"]
        mesh.attributes.new(name="Col", type="FLOAT_COLOR", domain="POINT").data.foreach_set("color", color)
    mesh.update()
    return mesh


def value_output(node):
    """The float output of a Named Attribute node (3.4 has one per type)."""
    return next(o for o in node.outputs if o.type == "VALUE" and o.enabled)


def points_material():
    """Each fire point adds its own colour (the splatter's, `Col`) and lets
    light through, as the splatter's soft particles do; soot puffs (`kind` 1)
    add nothing: the volume's soot darkens instead."""
    material = bpy.data.materials.new("dragonfire particles")
    material.use_nodes = True
    material.blend_method = "BLEND"
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes.clear()
    color = nodes.new("ShaderNodeAttribute")
    color.attribute_name = "Col"
    kind = nodes.new("ShaderNodeAttribute")
    kind.attribute_name = "kind"
    fire = nodes.new("ShaderNodeMath")
    fire.operation = "SUBTRACT"
    fire.inputs[0].default_value = 1.0
    links.new(kind.outputs["Fac"], fire.inputs[1])
    strength = nodes.new("ShaderNodeMath")
    strength.operation = "MULTIPLY"
    strength.inputs[1].default_value = 0.2
    links.new(fire.outputs["Value"], strength.inputs[0])
    emission = nodes.new("ShaderNodeEmission")
    links.new(color.outputs["Color"], emission.inputs["Color"])
    links.new(strength.outputs["Value"], emission.inputs["Strength"])
    add = nodes.new("ShaderNodeAddShader")
    links.new(emission.outputs["Emission"], add.inputs[0])
    links.new(nodes.new("ShaderNodeBsdfTransparent").outputs["BSDF"], add.inputs[1])
    output = nodes.new("ShaderNodeOutputMaterial")
    links.new(add.outputs["Shader"], output.inputs["Surface"])
    return material


def points_node_group(material):
    """Mesh to Points with radius `pscale`, so Cycles renders spheres."""
    group = bpy.data.node_groups.new("dragonfire points", "GeometryNodeTree")
    group.inputs.new("NodeSocketGeometry", "Geometry")
    group.outputs.new("NodeSocketGeometry", "Geometry")
    nodes, links = group.nodes, group.links
    group_in, group_out = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    to_points = nodes.new("GeometryNodeMeshToPoints")
    radius = nodes.new("GeometryNodeInputNamedAttribute")
    radius.data_type = "FLOAT"
    radius.inputs["Name"].default_value = "pscale"
    set_material = nodes.new("GeometryNodeSetMaterial")
    set_material.inputs["Material"].default_value = material
    links.new(group_in.outputs[0], to_points.inputs["Mesh"])
    links.new(value_output(radius), to_points.inputs["Radius"])
    links.new(to_points.outputs["Points"], set_material.inputs["Geometry"])
    links.new(set_material.outputs["Geometry"], group_out.inputs[0])
    return group


@persistent
def show_frame_particles(scene, *_):
    """Swaps each imported particle object's mesh for the scene's frame."""
    for obj in scene.objects:
        meshes = obj.get("dragonfire_meshes")
        if not meshes:
            continue
        first = int(obj["dragonfire_first_frame"])
        index = min(max(scene.frame_current - first, 0), len(meshes) - 1)
        mesh = bpy.data.meshes.get(meshes[index])
        if mesh is not None and obj.data != mesh:
            obj.data = mesh


def import_particles(folder, frames=None):
    """One object whose mesh follows the frame: the PLY sequence in folder."""
    files = numbered_files(folder, "ply")
    chosen = sorted(f for f in files if frames is None or f in frames)
    if not chosen:
        return None
    names = []
    for frame in chosen:
        _, columns = read_ply(files[frame])
        names.append(particle_mesh(f"dragonfire particles.{frame:04d}", columns).name)
    obj = bpy.data.objects.new("dragonfire particles", bpy.data.meshes[names[0]])
    obj["dragonfire_meshes"] = names
    obj["dragonfire_first_frame"] = chosen[0]
    obj.rotation_euler = Y_UP_TO_Z_UP
    obj.modifiers.new("dragonfire points", "NODES").node_group = points_node_group(points_material())
    bpy.context.scene.collection.objects.link(obj)
    if show_frame_particles not in bpy.app.handlers.frame_change_pre:
        bpy.app.handlers.frame_change_pre.append(show_frame_particles)
    print(f"dragonfire: imported {len(chosen)} PLY frames, attributes "
          + " ".join(a.name for a in obj.data.attributes if not a.name.startswith(".")))
    return obj


def volume_material():
    """Principled Volume: blackbody emission from `temperature` (in kelvin, as
    the grid holds it), dark soot absorbing where `soot` is. (`density`, the
    fire particles per voxel, is there for shading of one's own.)"""
    material = bpy.data.materials.new("dragonfire volume")
    material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes.clear()
    volume = nodes.new("ShaderNodeVolumePrincipled")
    volume.inputs["Density Attribute"].default_value = "soot"
    volume.inputs["Density"].default_value = 1.0
    volume.inputs["Color"].default_value = (0.02, 0.02, 0.02, 1.0)
    volume.inputs["Temperature Attribute"].default_value = "temperature"
    volume.inputs["Temperature"].default_value = 1.0  # a scale of the attribute, 1000 by default
    volume.inputs["Blackbody Intensity"].default_value = 1.0
    output = nodes.new("ShaderNodeOutputMaterial")
    links.new(volume.outputs["Volume"], output.inputs["Volume"])
    return material


def import_volumes(folder, frames=None):
    """A volume object reading the VDB sequence in folder frame by frame."""
    files = numbered_files(folder, "vdb")
    chosen = sorted(f for f in files if frames is None or f in frames)
    if not chosen:
        return None
    volume = bpy.data.volumes.new("dragonfire volume")
    volume.filepath = files[chosen[0]]
    volume.is_sequence = True
    volume.frame_start = chosen[0]
    volume.frame_duration = chosen[-1] - chosen[0] + 1
    volume.frame_offset = chosen[0] - 1
    volume.sequence_mode = "CLIP"
    if hasattr(volume, "velocity_grid"):  # motion blur from `vel`, in m/s
        volume.velocity_grid = "vel"
        volume.velocity_unit = "SECOND"
    volume.materials.append(volume_material())
    obj = bpy.data.objects.new("dragonfire volume", volume)
    obj.rotation_euler = Y_UP_TO_Z_UP
    bpy.context.scene.collection.objects.link(obj)
    # The grids are those of the evaluated object at a frame of the sequence.
    bpy.context.scene.frame_set(chosen[0])
    grids = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data.grids
    if not grids.load():
        raise SystemExit(f"dragonfire: cannot read {files[chosen[0]]}: {grids.error_message}")
    print(f"dragonfire: imported {len(chosen)} VDB frames, grids " + " ".join(g.name for g in grids))
    return obj


def add_camera(scene_file):
    """The dragonfire scene's camera (its first keyframe), or a view of the origin."""
    import json
    from mathutils import Vector

    position, look_at, fov = [0.0, 0.55, 2.8], [0.0, 0.5, 0.0], 40.0
    if scene_file:
        with open(scene_file, encoding="utf-8") as f:
            camera = json.load(f).get("render", {}).get("camera", {})

        def first(value, default):
            if isinstance(value, dict) and "keys" in value:  # animated: its first key
                return value["keys"][0]["value"]
            return default if value is None else value

        position = first(camera.get("position"), position)
        look_at = first(camera.get("look_at"), look_at)
        fov = float(first(camera.get("fov"), fov))
    to_blender = lambda p: Vector((p[0], -p[2], p[1]))  # the objects' +90 degrees about X
    data = bpy.data.cameras.new("dragonfire camera")
    data.sensor_fit = "VERTICAL"
    data.angle_y = math.radians(fov)
    obj = bpy.data.objects.new("dragonfire camera", data)
    obj.location = to_blender(position)
    obj.rotation_euler = (to_blender(look_at) - obj.location).to_track_quat("-Z", "Y").to_euler()
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.scene.camera = obj
    return obj


def render(pattern, frames, width, height, samples):
    """Each frame through Cycles on the CPU; prints each image's mean."""
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    scene.cycles.transparent_max_bounces = 64  # the light of many points adds up
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    if scene.world is None:
        scene.world = bpy.data.worlds.new("dragonfire world")
    scene.world.use_nodes = False  # a black world: the fire is the only light
    scene.world.color = (0.0, 0.0, 0.0)
    for frame in frames:
        scene.frame_set(frame)
        scene.render.filepath = bpy.path.abspath(pattern)
        path = scene.render.frame_path(frame=frame)
        scene.render.filepath = path
        bpy.ops.render.render(write_still=True)
        image = bpy.data.images.load(path)
        pixels = list(image.pixels)
        mean = sum(pixels[i] for i in range(len(pixels)) if i % 4 != 3) / max(1, len(pixels) * 3 // 4)
        print(f"dragonfire: rendered frame {frame} to {path}, mean {mean:.6f}")
        bpy.data.images.remove(image)


def parse_frames(text):
    match = re.fullmatch(r"(\d+)-(\d+)", text or "")
    if not match or int(match.group(1)) > int(match.group(2)):
        raise SystemExit(f"dragonfire: --frames {text!r} (expected A-B with 1 <= A <= B)")
    return list(range(int(match.group(1)), int(match.group(2)) + 1))


def main(argv):
    import argparse

    parser = argparse.ArgumentParser(prog="blender -b -P dragonfire_blender.py --")
    parser.add_argument("out", help="a dragonfire output folder (particles/, volumes/)")
    parser.add_argument("--scene", help="the dragonfire scene whose camera to use")
    parser.add_argument("--frames", help="A-B: the frames to import (default: all)")
    parser.add_argument("--render", help="render each frame to this path pattern ('#' for digits)")
    parser.add_argument("--resolution", type=int, nargs=2, default=(320, 240), metavar=("W", "H"))
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--save", help="save the .blend here")
    args = parser.parse_args(argv)
    frames = parse_frames(args.frames) if args.frames else None
    # An empty scene: the factory startup's cube, light and camera go.
    for obj in list(bpy.context.scene.objects):
        bpy.data.objects.remove(obj)
    particles = import_particles(os.path.join(args.out, "particles"), frames)
    volumes = import_volumes(os.path.join(args.out, "volumes"), frames)
    if particles is None and volumes is None:
        raise SystemExit(f"dragonfire: {args.out} has no particles/*.ply or volumes/*.vdb (expected the OUT "
                         "of dragonfire simulate --particles and/or --volumes)")
    add_camera(args.scene)
    found = sorted(set(numbered_files(os.path.join(args.out, "particles"), "ply"))
                   | set(numbered_files(os.path.join(args.out, "volumes"), "vdb")))
    frames = frames or found
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = frames[0], frames[-1]
    if args.save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save))
    if args.render:
        render(args.render, frames, args.resolution[0], args.resolution[1], args.samples)


# The add-on: File > Import > dragonfire output folder --------------------------

if bpy is not None:

    class ImportDragonfire(bpy.types.Operator):
        """Import a dragonfire output folder's PLY and VDB sequences"""

        bl_idname = "import_scene.dragonfire"
        bl_label = "Import dragonfire output"
        directory: bpy.props.StringProperty(subtype="DIR_PATH")

        def execute(self, context):
            particles = import_particles(os.path.join(self.directory, "particles"))
            volumes = import_volumes(os.path.join(self.directory, "volumes"))
            if particles is None and volumes is None:
                self.report({"ERROR"}, f"{self.directory} has no particles/*.ply or volumes/*.vdb")
                return {"CANCELLED"}
            return {"FINISHED"}

        def invoke(self, context, event):
            context.window_manager.fileselect_add(self)
            return {"RUNNING_MODAL"}

    def menu_entry(self, context):
        self.layout.operator(ImportDragonfire.bl_idname, text="dragonfire output folder")

    def register():
        bpy.utils.register_class(ImportDragonfire)
        bpy.types.TOPBAR_MT_file_import.append(menu_entry)
        if show_frame_particles not in bpy.app.handlers.frame_change_pre:
            bpy.app.handlers.frame_change_pre.append(show_frame_particles)

    def unregister():
        bpy.types.TOPBAR_MT_file_import.remove(menu_entry)
        bpy.utils.unregister_class(ImportDragonfire)
        if show_frame_particles in bpy.app.handlers.frame_change_pre:
            bpy.app.handlers.frame_change_pre.remove(show_frame_particles)


if __name__ == "__main__" and bpy is not None:
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
