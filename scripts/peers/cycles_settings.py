"""Cycles render settings for comparisons with durer: unbiased and unfiltered, so that the
difference that remains is the renderers' (imported by cycles_scene.py and gltf_cycles.py,
both run inside Blender)."""

import bpy


def unbiased_cycles(width, height, spp, bounces, seed=0):
    """Cycles on the CPU, `spp` samples, `bounces` of every kind (0: direct light only), a
    1-pixel box filter, no denoising, adaptive sampling, clamping, glossy blur or light
    threshold, the Standard view transform and linear float EXR output."""
    scene = bpy.context.scene
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
    r.film_transparent = False
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0
    scene.view_settings.gamma = 1
    c = scene.cycles
    c.device = "CPU"
    c.samples = spp
    c.seed = seed
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0
    c.light_sampling_threshold = 0.0
    c.caustics_reflective = True
    c.caustics_refractive = True
    c.max_bounces = c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = bounces
    c.transparent_max_bounces = bounces
    c.volume_bounces = 0
    if hasattr(c, "use_light_tree"):  # Cycles 3.5 and later
        c.use_light_tree = False
    return scene


def environment_world(image_path, rotation_euler, interpolation="Linear", map_resolution=None):
    """An equirectangular environment as the scene's World: Texture Coordinate (Generated, the
    ray's direction) -> Mapping (a VECTOR rotation by `rotation_euler`, XYZ radians) ->
    Environment Texture (linear data, `interpolation`) -> Background of strength 1. With
    `map_resolution`, Cycles' world importance map has that resolution instead of its own."""
    world = bpy.data.worlds.new("environment")
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    nodes.clear()
    coords = nodes.new("ShaderNodeTexCoord")
    mapping = nodes.new("ShaderNodeMapping")
    mapping.vector_type = "VECTOR"
    mapping.inputs["Rotation"].default_value = rotation_euler
    tex = nodes.new("ShaderNodeTexEnvironment")
    tex.image = bpy.data.images.load(image_path, check_existing=True)
    tex.image.colorspace_settings.name = "Non-Color"  # linear data, passed through
    tex.interpolation = interpolation
    tex.projection = "EQUIRECTANGULAR"
    background = nodes.new("ShaderNodeBackground")
    background.inputs["Strength"].default_value = 1.0
    out = nodes.new("ShaderNodeOutputWorld")
    links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
    links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    links.new(tex.outputs["Color"], background.inputs["Color"])
    links.new(background.outputs["Background"], out.inputs["Surface"])
    if map_resolution:
        world.cycles.sampling_method = "MANUAL"
        world.cycles.sample_map_resolution = map_resolution
    return world
