//! The OpenGL 1.x calls equivalent to a scene: projection, camera, light model,
//! lights and each object's material and shading, as C source to paste into a
//! GLUT program. Where polyshade goes beyond GL 1.x (per-pixel Phong shading, the
//! Phong `(r.v)^s` lobe, flat shading at the centroid) a comment says what GL does
//! instead.

use polyshade::scene::{Cull, Projection, Scene, Shading};
use polyshade::Specular;
use std::fmt::Write as _;

fn f(v: f64) -> String {
    let s = format!("{v}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        format!("{s}f")
    } else {
        format!("{s}.0f")
    }
}

fn d(v: f64) -> String {
    let s = format!("{v}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

fn v4(c: glam::Vec4) -> String {
    format!(
        "{{{}, {}, {}, {}}}",
        f(c.x as f64),
        f(c.y as f64),
        f(c.z as f64),
        f(c.w as f64)
    )
}

/// The calls, as C.
pub fn gl_calls(scene: &Scene) -> String {
    let mut c = String::new();
    let _ = writeln!(
        c,
        "/* polyshade playground: the OpenGL 1.x state of this picture ({}x{}).\n   \
         Call once the window is {}x{}; draw each mesh where marked. */",
        scene.width, scene.height, scene.width, scene.height
    );
    let bg = scene.clear_color;
    let _ = writeln!(
        c,
        "glClearColor({}, {}, {}, {});\nglClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);\nglEnable(GL_DEPTH_TEST);\nglDepthFunc(GL_LESS);\n",
        f(bg.x as f64),
        f(bg.y as f64),
        f(bg.z as f64),
        f(bg.w as f64)
    );
    let aspect = scene.width as f64 / scene.height.max(1) as f64;
    let _ = writeln!(c, "glMatrixMode(GL_PROJECTION);\nglLoadIdentity();");
    match scene.camera.projection {
        Projection::Perspective {
            fovy_deg,
            near,
            far,
        } => {
            let _ = writeln!(
                c,
                "gluPerspective({}, {}, {}, {});",
                d(fovy_deg),
                d(aspect),
                d(near),
                d(far)
            );
        }
        Projection::Ortho {
            left,
            right,
            bottom,
            top,
            near,
            far,
        } => {
            let _ = writeln!(
                c,
                "glOrtho({}, {}, {}, {}, {}, {});",
                d(left),
                d(right),
                d(bottom),
                d(top),
                d(near),
                d(far)
            );
        }
    }
    let (e, o, u) = (scene.camera.eye, scene.camera.center, scene.camera.up);
    let _ = writeln!(
        c,
        "glMatrixMode(GL_MODELVIEW);\nglLoadIdentity();\ngluLookAt({}, {}, {},  {}, {}, {},  {}, {}, {});\n",
        d(e.x),
        d(e.y),
        d(e.z),
        d(o.x),
        d(o.y),
        d(o.z),
        d(u.x),
        d(u.y),
        d(u.z)
    );
    let lm = &scene.light_model;
    let _ = writeln!(
        c,
        "glEnable(GL_LIGHTING);\n{{ GLfloat a[] = {}; glLightModelfv(GL_LIGHT_MODEL_AMBIENT, a); }}\n\
         glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, {});\nglLightModeli(GL_LIGHT_MODEL_TWO_SIDE, {});\n\
         glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, {});",
        v4(lm.ambient),
        if lm.local_viewer { "GL_TRUE" } else { "GL_FALSE" },
        if lm.two_side { "GL_TRUE" } else { "GL_FALSE" },
        if lm.separate_specular {
            "GL_SEPARATE_SPECULAR_COLOR"
        } else {
            "GL_SINGLE_COLOR"
        }
    );
    if scene.specular == Specular::Phong {
        let _ = writeln!(
            c,
            "/* the Phong lobe (r.v)^s is not GL's: GL 1.x computes Blinn's (n.h)^s */"
        );
    }
    let _ = writeln!(
        c,
        "/* lights are given in world space: set them with the camera's matrix current */"
    );
    for (i, l) in scene.lights.iter().enumerate() {
        let n = format!("GL_LIGHT{i}");
        let _ = writeln!(
            c,
            "glEnable({n});\n{{ GLfloat p[] = {}; glLightfv({n}, GL_POSITION, p); }}\n\
             {{ GLfloat a[] = {}; glLightfv({n}, GL_AMBIENT, a); }}\n\
             {{ GLfloat d[] = {}; glLightfv({n}, GL_DIFFUSE, d); }}\n\
             {{ GLfloat s[] = {}; glLightfv({n}, GL_SPECULAR, s); }}",
            v4(l.position),
            v4(l.ambient),
            v4(l.diffuse),
            v4(l.specular)
        );
        if l.position.w != 0.0 {
            let [kc, kl, kq] = l.attenuation;
            let _ = writeln!(
                c,
                "glLightf({n}, GL_CONSTANT_ATTENUATION, {});\nglLightf({n}, GL_LINEAR_ATTENUATION, {});\nglLightf({n}, GL_QUADRATIC_ATTENUATION, {});",
                f(kc as f64),
                f(kl as f64),
                f(kq as f64)
            );
        }
        if l.spot_cutoff < 180.0 {
            let sd = l.spot_direction;
            let _ = writeln!(
                c,
                "{{ GLfloat d[] = {{{}, {}, {}}}; glLightfv({n}, GL_SPOT_DIRECTION, d); }}\n\
                 glLightf({n}, GL_SPOT_CUTOFF, {});\nglLightf({n}, GL_SPOT_EXPONENT, {});",
                f(sd.x as f64),
                f(sd.y as f64),
                f(sd.z as f64),
                f(l.spot_cutoff as f64),
                f(l.spot_exponent as f64)
            );
        }
    }
    for (i, o) in scene.objects.iter().enumerate() {
        let _ = writeln!(
            c,
            "\n/* object {i}: {} triangles */",
            o.mesh.triangle_count()
        );
        let m = &o.material;
        let face = if lm.two_side && o.back_material != o.material {
            "GL_FRONT"
        } else {
            "GL_FRONT_AND_BACK"
        };
        let _ = writeln!(
            c,
            "{{ GLfloat a[] = {}; glMaterialfv({face}, GL_AMBIENT, a); }}\n\
             {{ GLfloat d[] = {}; glMaterialfv({face}, GL_DIFFUSE, d); }}\n\
             {{ GLfloat s[] = {}; glMaterialfv({face}, GL_SPECULAR, s); }}\n\
             {{ GLfloat e[] = {}; glMaterialfv({face}, GL_EMISSION, e); }}\n\
             glMaterialf({face}, GL_SHININESS, {});",
            v4(m.ambient),
            v4(m.diffuse),
            v4(m.specular),
            v4(m.emission),
            f(m.shininess as f64)
        );
        let shade = match o.shading {
            Shading::Flat => {
                "glShadeModel(GL_FLAT); /* polyshade's flat lights each face at its centroid with the face normal: in GL, send that normal before the face's last vertex */"
            }
            Shading::FlatProvoking => "glShadeModel(GL_FLAT);",
            Shading::Gouraud => "glShadeModel(GL_SMOOTH);",
            Shading::Phong => {
                "glShadeModel(GL_SMOOTH); /* Phong shading lights every pixel: GL 1.x lights vertices (Gouraud); a GLSL shader does it per pixel */"
            }
        };
        let _ = writeln!(c, "{shade}");
        match o.cull {
            Cull::None => {
                let _ = writeln!(c, "glDisable(GL_CULL_FACE);");
            }
            Cull::Back => {
                let _ = writeln!(c, "glEnable(GL_CULL_FACE); glCullFace(GL_BACK);");
            }
            Cull::Front => {
                let _ = writeln!(c, "glEnable(GL_CULL_FACE); glCullFace(GL_FRONT);");
            }
        }
        if o.normalize {
            let _ = writeln!(c, "glEnable(GL_NORMALIZE);");
        }
        let model: Vec<String> = o.model.to_cols_array().iter().map(|&v| d(v)).collect();
        let _ = writeln!(
            c,
            "glPushMatrix();\n{{ GLdouble m[] = {{{}}}; glMultMatrixd(m); }}\n\
             /* glBegin(GL_TRIANGLES); per vertex glNormal3f(...); glVertex3f(...); glEnd(); */\n\
             glPopMatrix();",
            model.join(", ")
        );
    }
    c
}
