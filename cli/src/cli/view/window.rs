//! The window: winit's event loop and a softbuffer surface the CPU writes the
//! frames into (no OpenGL: any X11 or Wayland session, Xvfb included). Events
//! become [`ViewState`] changes; a frame is drawn on each change, without
//! supersampling while the camera moves and at the full `--aa` once it stops.

use super::draw::{self, Painter, Quality, SLOW_FRAME_MS};
use super::state::{Action, ViewState};
use super::Saver;
use anyhow::{anyhow, Result};
use polyshade::Image;
use std::num::NonZeroU32;
use std::rc::Rc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, ModifiersState, NamedKey};
use winit::window::{Window, WindowId};

/// How long after the last camera motion the frame is refined to the full `--aa`.
const SETTLE: Duration = Duration::from_millis(150);

#[derive(Clone, Copy, PartialEq, Eq)]
enum Drag {
    None,
    Orbit,
    Pan,
    Light,
}

struct App {
    state: ViewState,
    painter: Painter,
    saver: Saver,
    title: String,
    window: Option<Rc<Window>>,
    surface: Option<softbuffer::Surface<Rc<Window>, Rc<Window>>>,
    modifiers: ModifiersState,
    drag: Drag,
    cursor: Option<PhysicalPosition<f64>>,
    /// When the camera last moved; `None` once the frame shown is refined.
    moved_at: Option<Instant>,
    /// The last moving frame at full resolution was slower than [`SLOW_FRAME_MS`].
    slow: bool,
    /// The frame shown (for `p`).
    shown: Option<Image>,
    /// Print each frame's time to standard error (POLYSHADE_VIEW_LOG=1).
    log: bool,
    error: Option<anyhow::Error>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error.get_or_insert(e);
        event_loop.exit();
    }

    fn scale(&self) -> f32 {
        self.window
            .as_ref()
            .map_or(1.0, |w| w.scale_factor() as f32)
            .clamp(0.5, 4.0)
    }

    fn moving(&self) -> bool {
        self.drag != Drag::None || self.moved_at.is_some_and(|t| t.elapsed() < SETTLE)
    }

    fn redraw(&mut self) -> Result<()> {
        let Some(window) = self.window.clone() else {
            return Ok(());
        };
        let size = window.inner_size();
        let (Some(w), Some(h)) = (NonZeroU32::new(size.width), NonZeroU32::new(size.height)) else {
            return Ok(()); // minimized
        };
        if (self.state.scene.width, self.state.scene.height) != (w.get(), h.get()) {
            self.state.scene.width = w.get();
            self.state.scene.height = h.get();
        }
        let moving = self.moving();
        if !moving {
            self.moved_at = None;
            self.slow = false;
        }
        let quality = draw::quality_of(moving, self.slow);
        let mut image = self.painter.frame(&self.state, quality)?;
        if quality == (Quality::Moving { half: false }) && self.painter.last_ms > SLOW_FRAME_MS {
            self.slow = true;
        }
        let scale = self.scale();
        if self.state.hud || self.drag == Drag::Light {
            draw::light_markers(&mut image, &self.state, scale);
        }
        if self.state.hud {
            let lines = draw::hud_lines(&self.state, &self.painter, quality);
            draw::draw_hud(&mut image, &lines, scale);
        }
        if self.state.help {
            draw::draw_help(&mut image, scale);
        }
        let Some(surface) = self.surface.as_mut() else {
            return Ok(());
        };
        surface
            .resize(w, h)
            .map_err(|e| anyhow!("cannot size the window's surface: {e}"))?;
        let mut buffer = surface
            .buffer_mut()
            .map_err(|e| anyhow!("cannot draw into the window: {e}"))?;
        draw::to_xrgb(&image, &mut buffer);
        window.pre_present_notify();
        buffer
            .present()
            .map_err(|e| anyhow!("cannot show the frame: {e}"))?;
        if self.log {
            eprintln!(
                "polyshade view: frame {}x{} {:?} {:.1} ms",
                w, h, quality, self.painter.last_ms
            );
        }
        self.shown = Some(image);
        if moving {
            self.moved_at.get_or_insert_with(Instant::now);
        }
        Ok(())
    }

    fn camera_moved(&mut self) {
        self.moved_at = Some(Instant::now());
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, key: &Key) -> Result<()> {
        let action = match key {
            Key::Named(NamedKey::Escape) => Action::Quit,
            Key::Character(s) => self.state.key(s.as_str()),
            _ => Action::None,
        };
        match action {
            Action::None => {}
            Action::Redraw => {
                if let Some(w) = &self.window {
                    w.request_redraw();
                }
            }
            Action::Quit => event_loop.exit(),
            Action::Save => {
                if let Some(img) = &self.shown {
                    let path = self.saver.save(img)?;
                    super::super::print_out(&format!("{}\n", path.display()))?;
                }
            }
            Action::Print => {
                super::super::print_out(&super::state_text(&self.state, &self.saver))?;
            }
        }
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let attrs = Window::default_attributes()
            .with_title(self.title.clone())
            .with_inner_size(PhysicalSize::new(
                self.state.scene.width,
                self.state.scene.height,
            ));
        let made = (|| -> Result<_> {
            let window = Rc::new(
                event_loop
                    .create_window(attrs)
                    .map_err(|e| anyhow!("cannot open a window: {e}"))?,
            );
            let context = softbuffer::Context::new(window.clone())
                .map_err(|e| anyhow!("cannot draw into a window here: {e}"))?;
            let surface = softbuffer::Surface::new(&context, window.clone())
                .map_err(|e| anyhow!("cannot draw into the window: {e}"))?;
            Ok((window, surface))
        })();
        match made {
            Ok((window, surface)) => {
                window.request_redraw();
                self.window = Some(window);
                self.surface = Some(surface);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let result = match event {
            WindowEvent::CloseRequested | WindowEvent::Destroyed => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::RedrawRequested => self.redraw(),
            WindowEvent::Resized(_) | WindowEvent::ScaleFactorChanged { .. } => {
                // the size (physical pixels) is read when drawing; the HUD follows
                // the scale factor
                if let Some(w) = &self.window {
                    w.request_redraw();
                }
                Ok(())
            }
            WindowEvent::ModifiersChanged(m) => {
                self.modifiers = m.state();
                Ok(())
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                self.key(event_loop, &event.logical_key)
            }
            WindowEvent::MouseInput { state, button, .. } => {
                match state {
                    ElementState::Pressed if self.drag == Drag::None => {
                        self.drag = match button {
                            MouseButton::Left if self.modifiers.shift_key() => Drag::Light,
                            MouseButton::Left => Drag::Orbit,
                            MouseButton::Right | MouseButton::Middle => Drag::Pan,
                            _ => Drag::None,
                        };
                    }
                    ElementState::Released if self.drag != Drag::None => {
                        self.drag = Drag::None;
                        self.camera_moved();
                    }
                    _ => {}
                }
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some(last) = self.cursor {
                    let (dx, dy) = (position.x - last.x, position.y - last.y);
                    if (dx, dy) != (0.0, 0.0) {
                        match self.drag {
                            Drag::None => {}
                            Drag::Orbit => self.state.orbit(dx, dy),
                            Drag::Pan => self.state.pan(dx, dy),
                            Drag::Light => self.state.move_light(dx, dy),
                        }
                        if self.drag != Drag::None {
                            self.camera_moved();
                        }
                    }
                }
                self.cursor = Some(position);
                Ok(())
            }
            WindowEvent::CursorLeft { .. } => {
                self.cursor = None;
                Ok(())
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                if steps != 0.0 {
                    self.state.zoom(steps);
                    self.camera_moved();
                }
                Ok(())
            }
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        // refine to the full --aa once the camera has been still for SETTLE
        match self.moved_at {
            Some(t) if self.drag == Drag::None => {
                let due = t + SETTLE;
                if Instant::now() >= due {
                    if let Some(w) = &self.window {
                        w.request_redraw();
                    }
                    event_loop.set_control_flow(ControlFlow::Wait);
                } else {
                    event_loop.set_control_flow(ControlFlow::WaitUntil(due));
                }
            }
            _ => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }
}

/// Opens the window and runs until it is closed.
pub fn run(state: ViewState, painter: Painter, saver: Saver, title: String) -> Result<()> {
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow!("cannot open a window: {e} (polyshade view needs an X11 or Wayland display)")
    })?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let mut app = App {
        state,
        painter,
        saver,
        title,
        window: None,
        surface: None,
        modifiers: ModifiersState::empty(),
        drag: Drag::None,
        cursor: None,
        moved_at: None,
        slow: false,
        shown: None,
        log: std::env::var_os("POLYSHADE_VIEW_LOG").is_some_and(|v| v == "1"),
        error: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow!("the window's event loop failed: {e}"))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
