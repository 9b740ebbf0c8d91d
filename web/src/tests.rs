use super::*;
use state::{builtin_state, scene_toml, MeshChoice, BUILTIN_OBJECTS};

fn small(mut state: State) -> State {
    state.size = [64, 48];
    state
}

fn toml_of(meshes: &mut Meshes, state: &State) -> String {
    let extent = meshes.extent(state).unwrap();
    scene_toml(state, extent)
}

#[test]
fn the_default_state_is_a_scene_file_that_renders() {
    let mut meshes = Meshes::default();
    let state = small(State::default());
    let text = toml_of(&mut meshes, &state);
    let image = render_toml(&mut meshes, &text, None, 2).unwrap();
    assert_eq!((image.width, image.height), (64, 48));
    // opaque, and the torus covers part of it
    assert!(image.data.chunks_exact(4).all(|p| p[3] == 255));
    let background = image.data[..4].to_vec();
    let covered = image
        .data
        .chunks_exact(4)
        .filter(|p| *p != background)
        .count();
    assert!(covered > 200 && covered < 64 * 48, "{covered}");
}

#[test]
fn the_builtin_objects_are_the_library_scene_objects() {
    let mut meshes = Meshes::default();
    let state = builtin_state(&small(State::default()));
    let text = toml_of(&mut meshes, &state);
    let scene = meshes.scene(&text, None).unwrap();
    let builtin = polyshade::builtin::builtin_scene(64, 48);
    assert_eq!(scene.objects.len(), BUILTIN_OBJECTS.len());
    assert_eq!(scene.objects.len(), builtin.objects.len());
    for (i, (a, b)) in scene.objects.iter().zip(&builtin.objects).enumerate() {
        assert_eq!(a.model, b.model, "object {i}");
        assert_eq!(a.material, b.material, "object {i}");
        assert_eq!(a.shading, b.shading, "object {i}");
        assert_eq!(*a.mesh, *b.mesh, "object {i}");
    }
    assert_eq!(scene.lights, builtin.lights);
    assert_eq!(scene.light_model, builtin.light_model);
    assert_eq!(scene.clear_color, builtin.clear_color);
}

#[test]
fn terms_that_are_off_zero_the_material_colors() {
    let mut meshes = Meshes::default();
    let mut state = small(State::default());
    state.terms.specular = false;
    state.terms.ambient = false;
    let text = toml_of(&mut meshes, &state);
    let scene = meshes.scene(&text, None).unwrap();
    let m = scene.objects[0].material;
    assert_eq!(m.specular.truncate(), glam::Vec3::ZERO);
    assert_eq!(m.ambient.truncate(), glam::Vec3::ZERO);
    assert!(m.diffuse.x > 0.5, "{m:?}");
}

#[test]
fn an_eye_space_headlight_shines_from_the_camera() {
    let mut meshes = Meshes::default();
    let mut state = small(State::default());
    state.lights.truncate(1);
    state.lights[0].position = [0.0, 0.0, 1.0];
    let text = toml_of(&mut meshes, &state);
    let scene = meshes.scene(&text, None).unwrap();
    let to_eye = (scene.camera.eye - scene.camera.center).normalize();
    let l = scene.lights[0].position;
    assert_eq!(l.w, 0.0);
    assert!((l.truncate().as_dvec3().normalize() - to_eye).length() < 1e-5);
}

#[test]
fn a_state_with_missing_fields_takes_the_defaults() {
    let state: State = serde_json::from_str(r#"{"shading": "gouraud"}"#).unwrap();
    assert_eq!(state.shading, "gouraud");
    assert_eq!(state.lights, State::default().lights);
    let round: State = serde_json::from_str(&serde_json::to_string(&state).unwrap()).unwrap();
    assert_eq!(round, state);
}

const TRIANGLE_OBJ: &[u8] = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

#[test]
fn a_mesh_file_renders_and_a_malformed_one_keeps_it() {
    let mut meshes = Meshes::default();
    let (summary, _) = meshes.load("tri.obj", TRIANGLE_OBJ).unwrap();
    assert!(summary.starts_with("tri.obj: 1 triangles"), "{summary}");
    let mut state = small(State::default());
    state.mesh = MeshChoice {
        kind: "file".into(),
        file: "tri.obj".into(),
        ..MeshChoice::default()
    };
    state.scene_materials = false;
    let text = toml_of(&mut meshes, &state);
    assert!(text.contains("mesh = \"tri.obj\""), "{text}");
    let before = render_toml(&mut meshes, &text, None, 1).unwrap();
    // the error is the command line's, and the triangle stays
    let e = meshes.load("bad.obj", b"v 0 0 0\nf 1 2 7\n").unwrap_err();
    let from_file = polyshade::io::load_model_from_bytes(b"v 0 0 0\nf 1 2 7\n", "bad.obj")
        .unwrap_err()
        .to_string();
    assert_eq!(e, from_file);
    assert!(e.starts_with("bad.obj:"), "{e}");
    let after = render_toml(&mut meshes, &text, None, 1).unwrap();
    assert_eq!(before, after);
    // a scene that names a mesh the page does not have says so
    let other = text.replace("tri.obj", "other.obj");
    let e = render_toml(&mut meshes, &other, None, 1).unwrap_err();
    assert!(e.contains("other.obj: no such mesh on the page"), "{e}");
}

#[test]
fn every_shape_and_option_gives_a_valid_scene_file() {
    let mut meshes = Meshes::default();
    for shape in [
        "uv_sphere",
        "torus",
        "icosphere",
        "cube",
        "open_box",
        "plane_grid",
    ] {
        for shading in ["flat", "flat_gl", "gouraud", "phong"] {
            let mut state = small(State::default());
            state.mesh.shape = shape.into();
            state.mesh.tessellation = [3, 2];
            state.shading = shading.into();
            state.specular = "phong".into();
            state.lights[1].kind = "spot".into();
            state.lights[1].space = "sphere".into();
            let text = toml_of(&mut meshes, &state);
            let scene = meshes.scene(&text, Some((16, 12))).unwrap();
            assert_eq!(scene.width, 16);
            assert_eq!(scene.lights.len(), 2);
            assert!(gl::gl_calls(&scene).contains("glLightfv(GL_LIGHT1, GL_SPOT_DIRECTION"));
        }
    }
}

#[test]
fn the_size_given_renders_at_that_size() {
    let mut meshes = Meshes::default();
    let text = toml_of(&mut meshes, &small(State::default()));
    let half = render_toml(&mut meshes, &text, Some((32, 24)), 1).unwrap();
    assert_eq!((half.width, half.height), (32, 24));
}
