//! The colours of the plots and replays.

/// The agents' colours (sRGB), cycled by [`crate::AgentInfo::colour`]: the Okabe–Ito palette,
/// which colour-blind readers can tell apart, with blue first.
pub const PALETTE: [[u8; 3]; 8] = [
    [0x00, 0x72, 0xB2], // blue
    [0xE6, 0x9F, 0x00], // orange
    [0x00, 0x9E, 0x73], // bluish green
    [0xCC, 0x79, 0xA7], // reddish purple
    [0x56, 0xB4, 0xE9], // sky blue
    [0xD5, 0x5E, 0x00], // vermilion
    [0xF0, 0xE4, 0x42], // yellow
    [0x00, 0x00, 0x00], // black
];

/// The colour (sRGB) of collision marks: pure red, which is in no agent's colour.
pub const COLLISION_COLOUR: [u8; 3] = [0xFF, 0x00, 0x00];

/// The fill colour (sRGB) of static obstacles.
pub const OBSTACLE_COLOUR: [u8; 3] = [0xA0, 0xA0, 0xA0];

/// The colour (sRGB) of an agent with colour index `colour`: `PALETTE[colour % PALETTE.len()]`.
///
/// ```
/// use vrvo_cli::{agent_colour, PALETTE};
/// assert_eq!(agent_colour(0), [0x00, 0x72, 0xB2]);
/// assert_eq!(agent_colour(PALETTE.len() + 1), agent_colour(1));
/// ```
pub fn agent_colour(colour: usize) -> [u8; 3] {
    PALETTE[colour % PALETTE.len()]
}

/// The colour (sRGB) of the heading mark drawn on the disc of an agent with colour index `colour`:
/// black on the light colours of [`PALETTE`], white on the dark ones (Rec. 709 luminance of the
/// sRGB bytes above or below half), so the mark shows on every disc.
///
/// ```
/// use vrvo_cli::heading_colour;
/// assert_eq!(heading_colour(0), [0xFF, 0xFF, 0xFF]); // on blue
/// assert_eq!(heading_colour(6), [0x00, 0x00, 0x00]); // on yellow
/// ```
pub fn heading_colour(colour: usize) -> [u8; 3] {
    let [r, g, b] = agent_colour(colour).map(f64::from);
    if 0.2126 * r + 0.7152 * g + 0.0722 * b > 127.5 {
        [0x00, 0x00, 0x00]
    } else {
        [0xFF, 0xFF, 0xFF]
    }
}

/// A colour as CSS and SVG write it, `#RRGGBB`.
pub(crate) fn hex(colour: [u8; 3]) -> String {
    let [r, g, b] = colour;
    format!("#{r:02X}{g:02X}{b:02X}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_indices_cycle_through_the_palette() {
        assert_eq!(agent_colour(0), PALETTE[0]);
        assert_eq!(agent_colour(9), PALETTE[1]);
        assert_eq!(agent_colour(usize::MAX), PALETTE[usize::MAX % 8]);
    }

    #[test]
    fn palette_colours_are_distinct_and_none_is_the_collision_or_obstacle_colour() {
        for (i, a) in PALETTE.iter().enumerate() {
            assert_ne!(*a, COLLISION_COLOUR);
            assert_ne!(*a, OBSTACLE_COLOUR);
            assert_ne!(*a, [0xFF, 0xFF, 0xFF], "white is the background");
            for b in &PALETTE[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }

    #[test]
    fn heading_marks_differ_from_their_disc_in_every_palette_colour() {
        for colour in 0..PALETTE.len() {
            assert_ne!(
                heading_colour(colour),
                agent_colour(colour),
                "colour {colour}"
            );
        }
        assert_eq!(heading_colour(7), [0xFF, 0xFF, 0xFF], "white on black");
        assert_eq!(heading_colour(1), [0x00, 0x00, 0x00], "black on orange");
    }

    #[test]
    fn hex_is_upper_case_rrggbb() {
        assert_eq!(hex([0x00, 0x72, 0xB2]), "#0072B2");
    }
}
