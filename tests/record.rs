//! `compliance-display record`: tiny recordings decode back (frame count,
//! size, pixels), are repeatable bit for bit, and bad arguments, missing
//! ffmpeg, unwritable folders and Ctrl-C fail cleanly without leaving a file.
//!
//! Tests that render need a GPU adapter (Mesa's lavapipe will do). Without one
//! they fail, unless `ALLOW_NO_GPU=1` (then they print a loud warning and
//! pass). Argument and ffmpeg checks run before the GPU is opened, so those
//! tests run everywhere.

use std::io::{BufReader, Cursor};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use image::AnimationDecoder;

const BIN: &str = env!("CARGO_BIN_EXE_compliance-display");

/// A tiny recording: 64x36, 1 s at 5 fps = 5 frames.
const TINY: [&str; 8] = [
    "--scenario",
    "explore",
    "--size",
    "64x36",
    "--fps",
    "5",
    "--duration",
    "1",
];

fn record(out: &Path, extra: &[&str]) -> Output {
    Command::new(BIN)
        .arg("record")
        .args(TINY)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("cannot run the binary")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Files in `dir` (names), sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Whether rendering works here; without a GPU adapter prints a warning (or
/// panics unless `ALLOW_NO_GPU=1`).
fn have_gpu() -> bool {
    static GPU: OnceLock<bool> = OnceLock::new();
    *GPU.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let o = record(&dir.path().join("probe.gif"), &[]);
        if o.status.success() {
            return true;
        }
        let err = String::from_utf8_lossy(&o.stderr);
        if err.contains("no GPU adapter") {
            if !std::env::var("ALLOW_NO_GPU").is_ok_and(|v| v == "1") {
                panic!(
                    "no GPU adapter could be opened (set ALLOW_NO_GPU=1 to skip):\n{}",
                    text(&o)
                );
            }
            eprintln!("\n==============================================================");
            eprintln!("WARNING: record tests SKIPPED: no GPU adapter");
            eprintln!(
                "(install mesa-vulkan-drivers for lavapipe; skipped only because ALLOW_NO_GPU=1)"
            );
            eprintln!("==============================================================\n");
            return false;
        }
        panic!(
            "the probe recording failed for another reason:\n{}",
            text(&o)
        );
    })
}

fn gif_frames(path: &Path) -> Vec<image::RgbaImage> {
    let f = BufReader::new(std::fs::File::open(path).unwrap());
    let frames = image::codecs::gif::GifDecoder::new(f)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    frames.into_iter().map(|f| f.into_buffer()).collect()
}

fn apng_frames(path: &Path) -> Vec<image::RgbaImage> {
    let bytes = std::fs::read(path).unwrap();
    let dec = image::codecs::png::PngDecoder::new(Cursor::new(bytes)).unwrap();
    assert!(dec.is_apng().unwrap(), "{} is not an APNG", path.display());
    let frames = dec.apng().unwrap().into_frames().collect_frames().unwrap();
    frames.into_iter().map(|f| f.into_buffer()).collect()
}

/// Mean brightness (0..255) of an image.
fn mean(img: &image::RgbaImage) -> f64 {
    img.pixels()
        .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
        .sum::<f64>()
        / (img.width() * img.height()) as f64
}

fn assert_plausible(frames: &[image::RgbaImage], what: &str) {
    assert_eq!(frames.len(), 5, "{what}: frame count");
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f.dimensions(), (64, 36), "{what}: frame {k} size");
        let m = mean(f);
        assert!(
            m > 15.0 && m < 240.0,
            "{what}: frame {k} is blank (mean {m:.1})"
        );
    }
    // The fingertip presses and moves: the animation is not a still.
    assert_ne!(
        frames[0], frames[4],
        "{what}: first and last frames are identical"
    );
}

#[test]
fn gif_and_apng_decode_back() {
    if !have_gpu() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for name in ["tiny.gif", "tiny.png"] {
        let path = dir.path().join(name);
        let o = record(&path, &[]);
        assert!(o.status.success(), "{}", text(&o));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains("frames/s") && stdout.contains("render") && stdout.contains("encode"),
            "{stdout}"
        );
        let frames = if name.ends_with(".gif") {
            gif_frames(&path)
        } else {
            apng_frames(&path)
        };
        assert_plausible(&frames, name);
    }
    // Nothing but the two outputs (no temporary files).
    assert_eq!(listing(dir.path()), ["tiny.gif", "tiny.png"]);
}

#[test]
fn same_command_same_bytes() {
    if !have_gpu() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for ext in ["gif", "png"] {
        let (a, b) = (
            dir.path().join(format!("a.{ext}")),
            dir.path().join(format!("b.{ext}")),
        );
        for p in [&a, &b] {
            let o = record(p, &[]);
            assert!(o.status.success(), "{}", text(&o));
        }
        assert!(
            std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
            "two .{ext} recordings differ"
        );
    }
}

#[test]
fn frames_folder_holds_the_apng_frames_exactly() {
    if !have_gpu() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let frames_dir = dir.path().join("frames"); // created by the command
    let out = dir.path().join("tiny.png");
    let o = record(&out, &["--frames", frames_dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let names: Vec<String> = (0..5).map(|k| format!("frame_{k:05}.png")).collect();
    assert_eq!(listing(&frames_dir), names);
    // APNG is lossless and stores changed rectangles: composited, each frame
    // must equal the PNG written for it.
    let animated = apng_frames(&out);
    for (k, name) in names.iter().enumerate() {
        let png = image::open(frames_dir.join(name)).unwrap().to_rgba8();
        assert_eq!(png.dimensions(), (64, 36));
        assert!(png == animated[k], "APNG frame {k} differs from {name}");
    }
    // GIF: the same frames within the 255-colour palette's error.
    let gif = dir.path().join("tiny.gif");
    let o = record(&gif, &[]);
    assert!(o.status.success(), "{}", text(&o));
    for (k, g) in gif_frames(&gif).iter().enumerate() {
        let png = image::open(frames_dir.join(&names[k])).unwrap().to_rgba8();
        let err: f64 = png
            .pixels()
            .zip(g.pixels())
            .map(|(a, b)| {
                (0..3)
                    .map(|c| (a[c] as f64 - b[c] as f64).abs())
                    .sum::<f64>()
                    / 3.0
            })
            .sum::<f64>()
            / (64.0 * 36.0);
        assert!(
            err < 6.0,
            "GIF frame {k}: mean error {err:.2} against the PNG"
        );
    }
}

fn ffmpeg_on_path() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn mp4_through_ffmpeg() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tiny.mp4");
    if !ffmpeg_on_path() {
        eprintln!(
            "NOTE: ffmpeg is not on PATH: the MP4 recording is not tested, only its error message"
        );
        let o = record(&out, &[]);
        assert!(!o.status.success(), "{}", text(&o));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("apt-get install ffmpeg"),
            "{}",
            text(&o)
        );
        assert!(listing(dir.path()).is_empty(), "{:?}", listing(dir.path()));
        return;
    }
    if !have_gpu() {
        return;
    }
    let o = record(&out, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.len() > 100 && &bytes[4..8] == b"ftyp", "not an MP4");
    assert_eq!(listing(dir.path()), ["tiny.mp4"]);
    // Five frames, if ffprobe is there to count them.
    if let Ok(p) = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-count_frames",
            "-select_streams",
            "v:0",
            "-show_entries",
            "stream=nb_read_frames,width,height",
        ])
        .args(["-of", "csv=p=0"])
        .arg(&out)
        .output()
        && p.status.success()
    {
        assert_eq!(String::from_utf8_lossy(&p.stdout).trim(), "64,36,5");
    }
}

#[test]
fn mp4_without_ffmpeg_names_the_package() {
    let dir = tempfile::tempdir().unwrap();
    let empty = tempfile::tempdir().unwrap(); // a PATH without ffmpeg
    let out = dir.path().join("tiny.mp4");
    let o = Command::new(BIN)
        .arg("record")
        .args(TINY)
        .arg("--out")
        .arg(&out)
        .env("PATH", empty.path())
        .output()
        .unwrap();
    assert!(!o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ffmpeg") && err.contains("apt-get install ffmpeg"),
        "{}",
        text(&o)
    );
    assert!(!err.contains("panicked"), "{}", text(&o));
    assert!(
        listing(dir.path()).is_empty(),
        "left behind: {:?}",
        listing(dir.path())
    );
}

/// The tiny arguments with `overrides` (flag, value) replacing or adding to them.
fn tiny_with(overrides: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = TINY.iter().map(|s| s.to_string()).collect();
    for pair in overrides.chunks(2) {
        match args.iter().position(|a| a == pair[0]) {
            Some(i) => args[i + 1] = pair[1].to_string(),
            None => args.extend(pair.iter().map(|s| s.to_string())),
        }
    }
    args
}

/// Runs `record` with the tiny arguments and `overrides` (flag, value pairs)
/// into `out` and checks it fails with a message containing `needle`, no
/// panic and no file in `dir`.
fn fails_cleanly(dir: &Path, out: &Path, overrides: &[&str], needle: &str) {
    let o = Command::new(BIN)
        .arg("record")
        .args(tiny_with(overrides))
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        !o.status.success(),
        "{overrides:?} succeeded:\n{}",
        text(&o)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(needle),
        "{overrides:?}: expected '{needle}' in the message:\n{}",
        text(&o)
    );
    assert!(
        !err.contains("cannot be used multiple times"),
        "test bug: {overrides:?}"
    );
    assert!(
        !err.contains("panicked"),
        "{overrides:?} panicked:\n{}",
        text(&o)
    );
    assert!(
        listing(dir).is_empty(),
        "{overrides:?} left behind: {:?}",
        listing(dir)
    );
}

#[test]
fn bad_arguments_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let gif = d.join("x.gif");
    fails_cleanly(d, &d.join("x.avi"), &[], "unknown extension");
    fails_cleanly(d, &d.join("noext"), &[], "extension");
    fails_cleanly(d, &gif, &["--fps", "0"], "--fps");
    fails_cleanly(d, &gif, &["--fps", "121"], "--fps");
    fails_cleanly(d, &gif, &["--fps", "abc"], "--fps");
    fails_cleanly(d, &gif, &["--size", "0x10"], "size");
    fails_cleanly(d, &gif, &["--size", "64"], "WIDTHxHEIGHT");
    fails_cleanly(d, &gif, &["--size", "16384x16384"], "--size");
    fails_cleanly(d, &gif, &["--duration", "0"], "--duration");
    fails_cleanly(d, &gif, &["--duration", "-1"], "--duration");
    fails_cleanly(d, &gif, &["--duration", "601"], "--duration");
    fails_cleanly(d, &gif, &["--duration", "NaN"], "--duration");
    fails_cleanly(
        d,
        &gif,
        &["--scenario", "no-such-scenario"],
        "no-such-scenario",
    );
    fails_cleanly(d, &d.join("missing").join("x.gif"), &[], "does not exist");
    // An existing folder given as the output file.
    std::fs::create_dir(d.join("folder.gif")).unwrap();
    let o = record(&d.join("folder.gif"), &[]);
    assert!(
        !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("folder"),
        "{}",
        text(&o)
    );
    assert_eq!(listing(d), ["folder.gif"]);
}

#[test]
fn unwritable_folder_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let locked = dir.path().join("locked");
    std::fs::create_dir(&locked).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
        // root writes anyway: then only the /proc case below tells.
        if tempfile::tempfile_in(&locked).is_err() {
            fails_cleanly(&locked, &locked.join("x.gif"), &[], "cannot write");
            fails_cleanly(
                &locked,
                &dir.path().join("x.gif"),
                &["--frames", locked.to_str().unwrap()],
                "cannot write",
            );
        } else {
            eprintln!(
                "NOTE: running as root: a read-only folder is writable, checking /proc instead"
            );
        }
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    // A folder nobody can create files in.
    if cfg!(target_os = "linux") && Path::new("/proc/self").is_dir() {
        let o = record(Path::new("/proc/x.gif"), &[]);
        assert!(!o.status.success(), "{}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("cannot write") && !err.contains("panicked"),
            "{}",
            text(&o)
        );
        assert!(!Path::new("/proc/x.gif").exists());
    }
}

/// Ctrl-C, SIGTERM or SIGHUP mid-recording (with `--frames`): non-zero
/// exit, a message, no output, no temporary file, no frames.
#[cfg(unix)]
#[test]
fn interrupts_leave_no_file() {
    if !have_gpu() {
        return;
    }
    for signal in ["INT", "TERM", "HUP"] {
        interrupted_by(signal);
    }
}

#[cfg(unix)]
fn interrupted_by(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out: PathBuf = dir.path().join("long.gif");
    let frames = dir.path().join("frames");
    let child = Command::new(BIN)
        .args([
            "record",
            "--scenario",
            "explore",
            "--size",
            "320x180",
            "--fps",
            "30",
            "--duration",
            "20",
            "--frames",
        ])
        .arg(&frames)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the temporary file (the recording has started), then a bit.
    let started = std::time::Instant::now();
    let partial = || listing(dir.path()).iter().any(|f| f != "frames");
    while !partial() && started.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(partial(), "the recording never started");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("interrupted"),
        "{}",
        text(&o)
    );
    assert!(
        listing(dir.path()).is_empty(),
        "SIG{signal} left behind: {:?}",
        listing(dir.path())
    );
}

/// Frame k of a recording is the frame `render --time k/fps` draws, pixel
/// for pixel (the README's claim), in every view.
#[test]
fn recorded_frames_are_the_rendered_frames() {
    if !have_gpu() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for view in ["iso", "contact"] {
        let frames = dir.path().join(format!("frames-{view}"));
        let o = record(
            &dir.path().join(format!("{view}.png")),
            &["--frames", frames.to_str().unwrap(), "--view", view],
        );
        assert!(o.status.success(), "{}", text(&o));
        for (k, t) in [(0, "0"), (3, "0.6")] {
            let rendered = dir.path().join(format!("render-{view}-{k}.png"));
            let r = Command::new(BIN)
                .args([
                    "render",
                    "--scenario",
                    "explore",
                    "--size",
                    "64x36",
                    "--time",
                    t,
                ])
                .args(["--view", view, "--out"])
                .arg(&rendered)
                .output()
                .unwrap();
            assert!(r.status.success(), "{}", text(&r));
            let a = image::open(frames.join(format!("frame_{k:05}.png")))
                .unwrap()
                .to_rgba8();
            let b = image::open(&rendered).unwrap().to_rgba8();
            assert_eq!(a.dimensions(), b.dimensions());
            assert!(
                a.as_raw() == b.as_raw(),
                "{view}: frame {k} differs from render --time {t}"
            );
        }
    }
}
