//! Raster scan-out (notes: "Frame Buffer", "Raster Scanning"): the frame
//! buffer read out in raster order, as a display controller sends it down
//! a cable, with the blanking intervals and sync pulses of a standard video
//! timing; and that signal as a VCD waveform (IEEE 1364 value change dump,
//! which GTKWave opens).
//!
//! Consumes an image's 8-bit RGB bytes (the encoded values a DAC or a
//! TMDS encoder is given); produces a stream of [`Sample`]s, one per pixel
//! clock tick, and VCD text. Nothing here renders.
//!
//! A line is `active` pixels, then the front porch, the horizontal sync
//! pulse and the back porch (all blank); a frame is `active` lines then
//! the vertical front porch, sync and back porch lines. The vertical sync
//! pulse starts and ends at the leading edge of a horizontal sync pulse,
//! as VESA DMT and CEA-861 progressive formats specify, so it spans exactly
//! `v.sync × h.total()` ticks.

use std::fmt;
use std::io::{self, Write};
use std::path::Path;
use std::str::FromStr;

use super::{io_error, write_atomically};
use crate::error::{Error, Result};

/// One direction of a video timing, in pixels (horizontal) or lines
/// (vertical).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Timing {
    /// Visible pixels per line, or visible lines per frame.
    pub active: u32,
    /// Blank interval between the active part and the sync pulse.
    pub front_porch: u32,
    /// Width of the sync pulse.
    pub sync: u32,
    /// Blank interval between the sync pulse and the next active part.
    pub back_porch: u32,
    /// True when the pulse is high (positive polarity); false when the
    /// line idles high and the pulse is low.
    pub sync_positive: bool,
}

impl Timing {
    /// Active + front porch + sync + back porch.
    pub fn total(&self) -> u32 {
        self.active + self.front_porch + self.sync + self.back_porch
    }

    /// The first position of the sync pulse.
    pub fn sync_start(&self) -> u32 {
        self.active + self.front_porch
    }

    /// The wire level for "pulse asserted or not".
    #[inline]
    fn level(&self, asserted: bool) -> bool {
        asserted == self.sync_positive
    }
}

/// The most ticks one dump may hold (frames × ticks per frame): 2²⁷,
/// about 54 frames of 1920×1080 or 320 of 640×480, a few GB of VCD at most.
pub const MAX_DUMP_TICKS: u64 = 1 << 27;

/// A video mode: the pixel clock and the horizontal and vertical timings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VideoMode {
    /// Pixel clock in Hz.
    pub pixel_clock_hz: u64,
    /// Horizontal timing, in pixels.
    pub h: Timing,
    /// Vertical timing, in lines.
    pub v: Timing,
}

const fn timing(active: u32, fp: u32, sync: u32, bp: u32, positive: bool) -> Timing {
    Timing {
        active,
        front_porch: fp,
        sync,
        back_porch: bp,
        sync_positive: positive,
    }
}

/// The standard modes, by name.
///
/// Sources: VESA and Industry Standards and Guidelines for Computer Display
/// Monitor Timing (DMT), version 1.0 rev. 13 (2013): 640×480@60 Hz (DMT ID
/// 04h: 25.175 MHz, H 640+16+96+48 = 800, V 480+10+2+33 = 525, both syncs
/// negative) and 800×600@60 Hz (DMT ID 09h: 40.000 MHz, H 800+40+128+88 =
/// 1056, V 600+1+4+23 = 628, both positive). CTA/CEA-861 (-D and later),
/// table of video formats: 1280×720p@60 (VIC 4: 74.25 MHz, H
/// 1280+110+40+220 = 1650, V 720+5+5+20 = 750, positive) and 1920×1080p@60
/// (VIC 16: 148.5 MHz, H 1920+88+44+148 = 2200, V 1080+4+5+36 = 1125,
/// positive). The refresh rates follow: 25.175 MHz / (800 · 525) =
/// 59.94 Hz, 40 MHz / (1056 · 628) = 60.32 Hz, 74.25 MHz / (1650 · 750) =
/// 148.5 MHz / (2200 · 1125) = 60 Hz exactly.
pub const STANDARD_MODES: [(&str, VideoMode); 4] = [
    (
        "640x480@60",
        VideoMode {
            pixel_clock_hz: 25_175_000,
            h: timing(640, 16, 96, 48, false),
            v: timing(480, 10, 2, 33, false),
        },
    ),
    (
        "800x600@60",
        VideoMode {
            pixel_clock_hz: 40_000_000,
            h: timing(800, 40, 128, 88, true),
            v: timing(600, 1, 4, 23, true),
        },
    ),
    (
        "1280x720@60",
        VideoMode {
            pixel_clock_hz: 74_250_000,
            h: timing(1280, 110, 40, 220, true),
            v: timing(720, 5, 5, 20, true),
        },
    ),
    (
        "1920x1080@60",
        VideoMode {
            pixel_clock_hz: 148_500_000,
            h: timing(1920, 88, 44, 148, true),
            v: timing(1080, 4, 5, 36, true),
        },
    ),
];

/// The most ticks of one frame accepted for a custom mode (more than any
/// standard mode up to 8K needs).
pub const MAX_FRAME_TICKS: u64 = 1 << 27;

impl VideoMode {
    /// A standard mode by name (`640x480@60`, `800x600@60`, `1280x720@60`,
    /// `1920x1080@60`).
    pub fn standard(name: &str) -> Option<VideoMode> {
        STANDARD_MODES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, m)| *m)
    }

    /// Pixel clock ticks per frame.
    pub fn frame_ticks(&self) -> u64 {
        self.h.total() as u64 * self.v.total() as u64
    }

    /// Frames per second.
    pub fn refresh_hz(&self) -> f64 {
        self.pixel_clock_hz as f64 / self.frame_ticks() as f64
    }

    /// Checks a mode: active parts and sync pulses at least 1, a clock of at
    /// least 1 Hz, at most [`MAX_FRAME_TICKS`] ticks per frame.
    pub fn validate(&self) -> Result<()> {
        for (t, which) in [(self.h, "horizontal"), (self.v, "vertical")] {
            if t.active == 0 || t.sync == 0 {
                return Err(Error::invalid(format!(
                    "video mode: the {which} active part and sync pulse must be at least 1"
                )));
            }
            if t.active
                .checked_add(t.front_porch)
                .and_then(|s| s.checked_add(t.sync))
                .and_then(|s| s.checked_add(t.back_porch))
                .is_none()
            {
                return Err(Error::Limits(format!(
                    "video mode: the {which} total overflows"
                )));
            }
        }
        if self.pixel_clock_hz == 0 {
            return Err(Error::invalid(
                "video mode: the pixel clock must be at least 1 Hz",
            ));
        }
        if self.frame_ticks() > MAX_FRAME_TICKS {
            return Err(Error::Limits(format!(
                "video mode: {} ticks per frame is more than {MAX_FRAME_TICKS}",
                self.frame_ticks()
            )));
        }
        Ok(())
    }
}

impl fmt::Display for VideoMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let pol = |t: &Timing| if t.sync_positive { '+' } else { '-' };
        write!(
            f,
            "{}x{} at {} Hz pixel clock, {:.3} Hz refresh; H {}+{}+{}+{} = {} ({}sync), V {}+{}+{}+{} = {} ({}sync)",
            self.h.active,
            self.v.active,
            self.pixel_clock_hz,
            self.refresh_hz(),
            self.h.active,
            self.h.front_porch,
            self.h.sync,
            self.h.back_porch,
            self.h.total(),
            pol(&self.h),
            self.v.active,
            self.v.front_porch,
            self.v.sync,
            self.v.back_porch,
            self.v.total(),
            pol(&self.v),
        )
    }
}

impl FromStr for VideoMode {
    type Err = String;
    /// A standard name, or `custom:HA,HFP,HS,HBP,VA,VFP,VS,VBP,CLOCK_HZ`
    /// with optional `,+` or `,-` for the horizontal then the vertical sync
    /// polarity (default positive), e.g. `custom:8,2,2,2,4,1,1,1,1000000`.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        if let Some(m) = VideoMode::standard(s) {
            return Ok(m);
        }
        let names: Vec<&str> = STANDARD_MODES.iter().map(|(n, _)| *n).collect();
        let bad = || {
            format!(
                "unknown video mode '{s}' (expected {}, or custom:HA,HFP,HS,HBP,VA,VFP,VS,VBP,CLOCK_HZ[,+|-][,+|-])",
                names.join(", ")
            )
        };
        let body = s.strip_prefix("custom:").ok_or_else(bad)?;
        let parts: Vec<&str> = body.split(',').map(str::trim).collect();
        if !(9..=11).contains(&parts.len()) {
            return Err(bad());
        }
        let n: Vec<u64> = parts[..9]
            .iter()
            .map(|p| p.parse::<u64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad())?;
        let polarity = |i: usize| match parts.get(i) {
            None | Some(&"+") => Ok(true),
            Some(&"-") => Ok(false),
            Some(_) => Err(bad()),
        };
        let u =
            |v: u64| u32::try_from(v).map_err(|_| format!("video mode '{s}': {v} is too large"));
        let mode = VideoMode {
            h: timing(u(n[0])?, u(n[1])?, u(n[2])?, u(n[3])?, polarity(9)?),
            v: timing(u(n[4])?, u(n[5])?, u(n[6])?, u(n[7])?, polarity(10)?),
            pixel_clock_hz: n[8],
        };
        mode.validate().map_err(|e| e.to_string())?;
        Ok(mode)
    }
}

/// The signal during one pixel clock tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sample {
    /// Ticks since the first pixel of the first frame.
    pub tick: u64,
    /// The frame, from 0.
    pub frame: u32,
    /// Position in the line, 0 ≤ x < `h.total()`; visible when < `h.active`.
    pub x: u32,
    /// Line in the frame, 0 ≤ y < `v.total()`; visible when < `v.active`.
    pub y: u32,
    /// The pixel's bytes; black while blank.
    pub rgb: [u8; 3],
    /// Horizontal sync, the level on the wire (polarity applied).
    pub hsync: bool,
    /// Vertical sync, the level on the wire (polarity applied).
    pub vsync: bool,
    /// True outside the active area (the inverse of DVI's data enable).
    pub blank: bool,
}

/// The scan-out of an image under a mode, for some frames: an iterator of
/// [`Sample`]s in raster order.
#[derive(Clone, Debug)]
pub struct ScanOut<'a> {
    mode: VideoMode,
    rgb: &'a [u8],
    tick: u64,
    end: u64,
}

impl<'a> ScanOut<'a> {
    /// The scan-out of `frames` frames of a `width × height` image given as
    /// row-major 8-bit RGB bytes. Errors unless the image has exactly the
    /// mode's active size, the mode is valid and `frames` is at least 1.
    pub fn new(
        mode: VideoMode,
        width: u32,
        height: u32,
        rgb: &'a [u8],
        frames: u32,
    ) -> Result<ScanOut<'a>> {
        mode.validate()?;
        if (width, height) != (mode.h.active, mode.v.active) {
            return Err(Error::invalid(format!(
                "the image is {width}x{height} but the video mode shows {}x{}",
                mode.h.active, mode.v.active
            )));
        }
        if rgb.len() as u64 != 3 * width as u64 * height as u64 {
            return Err(Error::invalid(format!(
                "{} bytes are not a {width}x{height} RGB image",
                rgb.len()
            )));
        }
        if frames == 0 {
            return Err(Error::invalid("the scan-out needs at least 1 frame"));
        }
        if mode.frame_ticks() * frames as u64 > MAX_DUMP_TICKS {
            return Err(Error::Limits(format!(
                "{frames} frames of {} ticks are more than {MAX_DUMP_TICKS} ticks",
                mode.frame_ticks()
            )));
        }
        Ok(ScanOut {
            mode,
            rgb,
            tick: 0,
            end: mode.frame_ticks() * frames as u64,
        })
    }

    /// The mode.
    pub fn mode(&self) -> &VideoMode {
        &self.mode
    }

    /// The sample at `tick` (which need not be the iterator's position).
    pub fn sample(&self, tick: u64) -> Sample {
        let m = &self.mode;
        let (ht, frame_ticks) = (m.h.total() as u64, m.frame_ticks());
        let in_frame = tick % frame_ticks;
        let (x, y) = ((in_frame % ht) as u32, (in_frame / ht) as u32);
        let blank = x >= m.h.active || y >= m.v.active;
        let hs = m.h.sync_start();
        let h_asserted = (hs..hs + m.h.sync).contains(&x);
        // The vertical pulse runs from the leading edge of the horizontal
        // pulse of its first line to that of the line after its last.
        let vs_from = m.v.sync_start() as u64 * ht + hs as u64;
        let vs_to = vs_from + m.v.sync as u64 * ht;
        let shifted = (in_frame + frame_ticks - vs_from % frame_ticks) % frame_ticks;
        let v_asserted = shifted < vs_to - vs_from;
        let rgb = if blank {
            [0; 3]
        } else {
            let i = 3 * (y as usize * m.h.active as usize + x as usize);
            [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
        };
        Sample {
            tick,
            frame: (tick / frame_ticks) as u32,
            x,
            y,
            rgb,
            hsync: m.h.level(h_asserted),
            vsync: m.v.level(v_asserted),
            blank,
        }
    }
}

impl Iterator for ScanOut<'_> {
    type Item = Sample;

    fn next(&mut self) -> Option<Sample> {
        if self.tick >= self.end {
            return None;
        }
        let s = self.sample(self.tick);
        self.tick += 1;
        Some(s)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = (self.end - self.tick) as usize;
        (n, Some(n))
    }
}

impl ExactSizeIterator for ScanOut<'_> {}

/// The VCD time of a tick in picoseconds (the dump's timescale): exact
/// integer arithmetic, strictly increasing for any clock below 1 THz.
pub fn tick_time_ps(tick: u64, pixel_clock_hz: u64) -> u64 {
    (tick as u128 * 1_000_000_000_000u128 / pixel_clock_hz as u128) as u64
}

/// Writes the scan-out as a VCD: `hsync`, `vsync`, `blank` (1 bit) and `r`,
/// `g`, `b` (8 bits) in module `video`, timescale 1 ps, one timestamp per
/// tick at which something changes, and a last one where the final tick
/// ends. Deterministic (no date).
pub fn write_vcd(scan: ScanOut<'_>, out: &mut impl Write) -> io::Result<()> {
    let mode = *scan.mode();
    writeln!(
        out,
        "$version pinhole {} scanout $end",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(out, "$comment {mode} $end")?;
    writeln!(out, "$timescale 1ps $end")?;
    writeln!(out, "$scope module video $end")?;
    for (id, name, bits) in [
        ('!', "hsync", 1),
        ('"', "vsync", 1),
        ('#', "blank", 1),
        ('$', "r", 8),
        ('%', "g", 8),
        ('&', "b", 8),
    ] {
        if bits == 1 {
            writeln!(out, "$var wire 1 {id} {name} $end")?;
        } else {
            writeln!(out, "$var wire {bits} {id} {name} [{}:0] $end", bits - 1)?;
        }
    }
    writeln!(out, "$upscope $end")?;
    writeln!(out, "$enddefinitions $end")?;
    let bit = |b: bool| if b { '1' } else { '0' };
    let mut last: Option<Sample> = None;
    let mut end_tick = 0;
    for s in scan {
        let t = tick_time_ps(s.tick, mode.pixel_clock_hz);
        match last {
            None => {
                writeln!(out, "#{t}")?;
                writeln!(out, "$dumpvars")?;
                writeln!(out, "{}!", bit(s.hsync))?;
                writeln!(out, "{}\"", bit(s.vsync))?;
                writeln!(out, "{}#", bit(s.blank))?;
                writeln!(out, "b{:08b} $", s.rgb[0])?;
                writeln!(out, "b{:08b} %", s.rgb[1])?;
                writeln!(out, "b{:08b} &", s.rgb[2])?;
                writeln!(out, "$end")?;
            }
            Some(p) => {
                if p.hsync == s.hsync && p.vsync == s.vsync && p.blank == s.blank && p.rgb == s.rgb
                {
                    end_tick = s.tick + 1;
                    continue;
                }
                writeln!(out, "#{t}")?;
                if p.hsync != s.hsync {
                    writeln!(out, "{}!", bit(s.hsync))?;
                }
                if p.vsync != s.vsync {
                    writeln!(out, "{}\"", bit(s.vsync))?;
                }
                if p.blank != s.blank {
                    writeln!(out, "{}#", bit(s.blank))?;
                }
                for (k, id) in ['$', '%', '&'].into_iter().enumerate() {
                    if p.rgb[k] != s.rgb[k] {
                        writeln!(out, "b{:08b} {id}", s.rgb[k])?;
                    }
                }
            }
        }
        last = Some(s);
        end_tick = s.tick + 1;
    }
    writeln!(out, "#{}", tick_time_ps(end_tick, mode.pixel_clock_hz))
}

/// [`write_vcd`] to a file, atomically.
pub fn write_vcd_file(scan: ScanOut<'_>, path: &Path) -> Result<()> {
    write_atomically(path, |tmp| {
        let f = std::fs::File::create(tmp).map_err(|e| io_error(path, e))?;
        let mut w = io::BufWriter::new(f);
        write_vcd(scan, &mut w).map_err(|e| io_error(path, e))?;
        w.flush().map_err(|e| io_error(path, e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_to_the_standard_modes() {
        for (name, mode) in STANDARD_MODES {
            assert_eq!(name.parse::<VideoMode>().unwrap(), mode);
        }
        let m: VideoMode = "custom:8,2,2,2,4,1,1,1,1000000,-,+".parse().unwrap();
        assert_eq!(m.h, timing(8, 2, 2, 2, false));
        assert_eq!(m.v, timing(4, 1, 1, 1, true));
        for bad in [
            "640x480",
            "custom:8,2,2,2,4,1,1,1",
            "custom:0,2,2,2,4,1,1,1,100",
            "custom:8,2,0,2,4,1,1,1,100",
            "custom:8,2,2,2,4,1,1,1,0",
            "custom:8,2,2,2,4,1,1,1,100,x",
            "custom:99999,0,1,0,99999,0,1,0,100",
            "custom:4294967295,1,1,1,1,1,1,1,100",
        ] {
            assert!(bad.parse::<VideoMode>().is_err(), "{bad}");
        }
    }

    #[test]
    fn wrong_image_size_is_an_error() {
        let m = VideoMode::standard("640x480@60").unwrap();
        let rgb = vec![0u8; 3 * 4 * 4];
        assert!(ScanOut::new(m, 4, 4, &rgb, 1).is_err());
        let tiny: VideoMode = "custom:4,1,1,1,4,1,1,1,100".parse().unwrap();
        assert!(ScanOut::new(tiny, 4, 4, &rgb, 0).is_err());
        assert!(ScanOut::new(tiny, 4, 4, &rgb[1..], 1).is_err());
        assert_eq!(ScanOut::new(tiny, 4, 4, &rgb, 2).unwrap().len(), 2 * 7 * 7);
    }
}
