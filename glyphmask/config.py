"""Configuration: every tunable of the pipeline in one place."""

#: Maximum distance, in pixels, between a curve and its flattened polyline.
#: Well under the 1/16 px sample pitch (an eighth of it). Chords lie inside
#: convex arcs, so a flattened curve loses about 2/3 x tolerance of coverage
#: along its edge pixels: 0.005 here, small against the 16-sample error.
FLATTEN_TOLERANCE = 1.0 / 128.0

#: Upper bound on line segments per curve, so a curve scaled to absurd sizes
#: (1e12 px) cannot make flattening allocate without bound.
MAX_CURVE_SEGMENTS = 1024

#: Largest accepted coordinate magnitude after transforms. Beyond this, edge
#: arithmetic (x1 - x0, products) could overflow float64 to inf.
MAX_COORDINATE = 1e300

#: Largest canvas side accepted by fill_masks / fill.
MAX_CANVAS_SIDE = 32768

#: Winding counters (int32) the non-zero fill keeps at once; a shape whose
#: height x width x samples exceeds it is filled in bands of rows (each band
#: revisits the edges). 4 Mi counters = 16 MiB: any glyph fits in one band.
NONZERO_COUNTERS = 4 * 1024 * 1024

#: Sample counts with a defined rotated-grid pattern.
SAMPLE_COUNTS = (16, 64)

# -- scenes: half-plane masks, tiles, strokes --------------------------------

#: Scene vertices are snapped to multiples of 2^-VERTEX_SNAP_BITS px (1/256, as GPUs do),
#: which moves an edge by at most 1/512 px (an eighth of the 64-sample pitch) and makes
#: the edge function exact: with snapped coordinates within HALFPLANE_NEAR of the origin,
#: every difference and product fits the 53-bit mantissa, so shared vertices and edges
#: are decided exactly and a triangulation covers each sample once.
VERTEX_SNAP_BITS = 8

#: Vertices within this many pixels of the origin (both coordinates) anchor their edges
#: exactly (see VERTEX_SNAP_BITS: 2 * (16 + 8 + 2) + 1 <= 53 bits). Edges with both ends
#: farther away are re-anchored near the canvas with compensated arithmetic.
HALFPLANE_NEAR = 2.0**16

#: Hough table resolution for edge_masks="table": normal-angle bins over the half turn
#: of canonical directions, and signed-distance bins over the pixel's sample radius.
#: Each entry holds the certainly-inside samples and the ambiguous ones (those whose
#: side can change within the cell); ambiguous samples are evaluated exactly, so the
#: resolution trades table size for how often that happens, never for accuracy.
HALFPLANE_TABLE_ANGLES = 256
HALFPLANE_TABLE_DISTANCES = 256

#: Side of the square tiles scenes are binned into (px). bench/scene.py, 10k triangles on
#: 1024^2: 16 px 123 ms, 8 px 188, 32 px 169, 64 px 155 (a 256 x 256 table beat 64 and 1024 too).
SCENE_TILE = 16

#: Longest text of one scene text item (characters).
SCENE_MAX_TEXT = 10_000

#: Most fallback fonts a scene text item names.
SCENE_MAX_FALLBACK = 16

#: Largest accepted scene canvas side and triangle count.
SCENE_MAX_SIDE = 16384
SCENE_MAX_TRIANGLES = 1_000_000

#: Largest accepted scene coordinate magnitude: products of coordinate differences
#: stay far from float64 overflow.
SCENE_MAX_COORDINATE = 1e30

#: Scene rendering runs in chunks of whole tile rows of about this many (primitive, tile) entries;
#: glyphmask.cancel.check() runs between chunks, so a cancelled render stops within one.
SCENE_CHUNK_ENTRIES = 16384

#: Path and text items' sample masks are produced per band of tile rows, the band sized so that
#: all mask items together hold at most this many bytes of masks (at least one tile row).
SCENE_MASK_BAND_BYTES = 32 * 1024 * 1024

#: Miter joins longer than this multiple of the half width become bevels (SVG default).
STROKE_MITER_LIMIT = 4.0

#: Stroked paths ("stroke" items): curves are flattened to within this many px of the centre line before
#: stroking (the stroke's edges move by as much; tiny-skia's own curve pieces are about 1/8 px off).
STROKE_FLATTEN_TOLERANCE = 1.0 / 64.0

#: Dashes one stroked item may cut (its length / dash period x dashes per period): a bound on the work of a
#: long path with tiny dashes, checked before any dash is cut.
SCENE_MAX_DASHES = 100_000

#: Dash array entries of one stroked item.
SCENE_MAX_DASH_ARRAY = 64

#: Round caps and joins under a transform that is not a similarity (a disc becomes an ellipse) are drawn as
#: polygons of up to this many vertices, within FLATTEN_TOLERANCE of the ellipse where that is fewer.
SCENE_ELLIPSE_MAX_VERTICES = 256

# -- text ------------------------------------------------------------------------

#: Byte budget of the process-wide subpixel glyph cache (least recently used evicted).
GLYPH_CACHE_BYTES = 64 * 1024 * 1024

#: Entries of the shaping cache (least recently used evicted).
SHAPING_CACHE_ENTRIES = 4096

#: Prepared draws (layout + rasters + instance rows) kept for repeated render_text calls.
TEXT_RUN_CACHE_ENTRIES = 256

#: TextOptions kept by the raw keyword arguments that built them (glyphmask.options; small objects).
TEXT_OPTIONS_CACHE_ENTRIES = 1024

#: Outline text (stroke_width, Pillow's meaning: the glyph grown by this many px, round joins): the largest
#: accepted width, and the stacked canvas one miss batch of stroked glyphs is swept on (glyphmask.glyphstroke:
#: at most this many pixels, 8 bytes each, and rows, which keeps every vertex within HALFPLANE_NEAR).
MAX_STROKE_WIDTH = 256.0
#: Work estimates of a stroked glyph raster (glyphstroke.stroke_work: service budget, scene raster_work): this
#: many plain rasters of its grown size (the sweep's pieces overlap near the outline; bench/text.py section 6:
#: 8-10x at 16 px), plus its pieces' area: about STROKE_SEGMENTS * sqrt(size) flattened segments (DejaVu's "O":
#: 240, 472 and 933 at 64, 256 and 1024 px), each a quad and a disc covering about (2w + 1)^2 px (measured:
#: time grows as segments x w^2, 1.3 s for that "O" at 1024 px with w = 256).
STROKE_WORK = 10
STROKE_SEGMENTS = 30
STROKE_BATCH_PIXELS = 4 * 1024 * 1024
STROKE_BATCH_ROWS = 16384

#: Largest side and pixel count of a render_text image.
MAX_TEXT_SIDE = 16384
MAX_TEXT_PIXELS = 64 * 1024 * 1024

#: Default edge-mask method of scenes ("table" or "exact"; both give identical masks, so
#: time decides). bench/scene.py, 2 shared cores: exact was faster or within noise in every case
#: (10k triangles on 1024^2: 125 vs 123 ms; 100k: 1071 vs 1423 ms; grid mesh: 101 vs 124 ms;
#: 64 samples: 156 vs 204 ms): 16 or 64 compares per edge pixel beat a table load plus
#: the ambiguous samples' exact evaluation.
SCENE_EDGE_MASKS = "exact"

# -- memory and work budgets ----------------------------------------------------------

#: Total bytes all caches of a process may hold together (glyph rasters, shaping, layouts,
#: text plans, service results, font variants); each cache gets a share of it and is
#: bounded by bytes through the one LRU class (lru.LRUCache).
CACHE_MEMORY_BYTES = 256 * 1024 * 1024

#: Shares of CACHE_MEMORY_BYTES held by the text caches (bytes, each entry sized when stored):
#: shaping results, layouts, and render_text's prepared draws and plans (glyph instances, shared
#: glyph atlases; the plan memo of repeated calls).
SHAPING_CACHE_BYTES = CACHE_MEMORY_BYTES // 32
LAYOUT_CACHE_BYTES = CACHE_MEMORY_BYTES // 32
LAYOUT_CACHE_ENTRIES = 1024
TEXT_PLAN_CACHE_BYTES = CACHE_MEMORY_BYTES // 16
TEXT_ATLAS_CACHE_BYTES = CACHE_MEMORY_BYTES // 8

#: Glyph instances per window-kernel call of one text draw: a cancelled render stops between calls.
TEXT_DRAW_BATCH = 4096
#: A glyph raster of more pixels than this, of which at most half reaches the canvas, is rasterized cut to
#: that part for the draw alone (never cached): its cost is what reaches the canvas, not its size (a 1024 px
#: glyph is 8 MB at 64 samples; thousands of them may be stacked onto one pixel).
TEXT_CROP_PIXELS = 4096

#: The service's garbage-collector thresholds (gc.set_threshold), set after its warm-up has moved the
#: ~650,000 objects it leaves (numba's IR, fontTools' colour tables) out of the collector's view
#: (gc.freeze). A collection walks the generations it collects: a young one holds about threshold0 objects
#: (2,000: well under a millisecond), the middle one threshold0 x threshold1, and a full one the caches'
#: objects (about 55,000 after 2,500 texts: a few milliseconds), so full ones are made rare (100 middle ones
#: apart, about 2 million allocations) instead of one every ~1,000 requests. Counted per request by
#: bench/service.py (gc columns, from the service's glyphmask_gc_* metrics).
SERVICE_GC_THRESHOLDS = (2000, 10, 100)

#: Seconds a service render runs before the request starts watching for its client to disconnect (and
#: cancels the render if it does): most renders end sooner, and need no watcher task.
SERVICE_WATCH_AFTER_S = 0.05

# -- image encoding ------------------------------------------------------------------

#: zlib (level, strategy) of palette PNGs (every text render), PNG filter none (the spec's advice for
#: palettes). Measured by bench/service.py --encode on 289 text renders (4-96 px, four colourings): level 3
#: takes 0.58x level 6's time for 1.11x its bytes; level 1 0.52x for 1.25x; "rle" 0.43x, but it cannot
#: match a row against the row above, so large glyphs with vertical stems come out larger than Pillow's
#: RGBA PNG (16,401 px images 1.1-1.3x), where level 3 stays smaller above PNG_SMALL_PIXELS.
PNG_PALETTE_ZLIB = (3, "default")

#: Images of at most this many pixels are also encoded as truecolour and the smaller PNG is kept:
#: a palette's PLTE and tRNS chunks (up to 1 KiB) can outweigh what it saves on a few hundred pixels
#: (palette PNGs were larger than Pillow's up to 720 px in the corpus above, never beyond).
PNG_SMALL_PIXELS = 2048

#: zlib level of truecolour PNGs (images with more than 256 colours), encoded by Pillow with its
#: adaptive filters. 6 is Pillow's default, so such a response is never larger than Pillow's PNG.
PNG_TRUECOLOR_LEVEL = 6

# -- outline reader (glyf/gvar and CFF/CFF2 kernels): work per glyph bounded by these ---------------

#: Points of one decomposed glyph outline (after components and implied on-curve points).
#: The largest glyph of the bundled fonts has about 1,500; a TrueType glyph holds at most 65,535.
MAX_OUTLINE_POINTS = 262_144
#: Contours of one decomposed glyph outline.
MAX_OUTLINE_CONTOURS = 32_768
#: Nesting of composite glyphs (a component of a component ...), as HarfBuzz bounds it.
MAX_COMPOSITE_DEPTH = 16
#: Components visited while decomposing one glyph (each instance counts, so a tree that doubles
#: at every level is refused after this many, not after 2^depth).
MAX_COMPOSITE_COMPONENTS = 4096
#: Charstring operators executed for one CFF/CFF2 glyph (subroutine bodies count each time).
MAX_CHARSTRING_OPERATIONS = 100_000
#: Subroutine call depth of a charstring (the CFF spec's limit is 10).
MAX_SUBR_DEPTH = 10
#: Bytes of recently opened font files kept (with their content hash), so reopening a file
#: costs neither a read nor a hash (a share of CACHE_MEMORY_BYTES).
FONT_FILE_CACHE_BYTES = CACHE_MEMORY_BYTES // 16
#: WOFF and WOFF2 font files kept decompressed on disk (in _env.cache_home()/sfnt, by content hash), the
#: least recently opened dropped first: a new process opening one (the bundled emoji font, on every first
#: text call: 0.2 s of fontTools) reads the plain sfnt instead. 0: none kept.
SFNT_CACHE_FILES = 16
#: Fonts opened from files (glyphmask.font.open_font: resolve_font by path, the font folders' fonts), each
#: counted at twice its sfnt bytes (a share of CACHE_MEMORY_BYTES; a folder's FontSet holds its own fonts).
FONT_CACHE_BYTES = CACHE_MEMORY_BYTES // 8

# -- colour glyphs (glyphmask.colorfont) --
#: Paint nodes read for one COLR glyph (PaintColrGlyph expanded); Noto Color Emoji's largest has a few hundred.
COLOR_MAX_PAINTS = 4096
#: Colour stops of one COLR v1 ColorLine (the format allows 65,535; Noto Color Emoji's longest has a handful).
#: A ColorLine over it makes its glyph a ColorGlyphError (drawn from its outline, listed in Layout.undrawable)
#: rather than resampled: fewer stops would be a different gradient, drawn without a word.
COLOR_MAX_STOPS = 1024
#: Nesting depth of one COLR v1 paint graph.
COLOR_MAX_DEPTH = 32
#: Pixels of one decoded bitmap glyph (CBDT/sbix PNG), before scaling.
COLOR_MAX_BITMAP_PIXELS = 1024 * 1024
#: Pixels of one colour glyph's raster (an emoji at about 1000 px per em); larger ones are drawn from their outline.
COLOR_MAX_RASTER_PIXELS = 1024 * 1024
#: Paint work of one colour glyph: raster pixels x paint nodes (the numpy passes it costs).
COLOR_MAX_WORK = 64 * 1024 * 1024
#: Paint work of all colour glyphs of one text call (colorfont.color_work: work per pixel x pixels on the
#: canvas, per phase painted, plus each composite), checked before the first is painted: past it the call
#: is refused (ValueError naming the text and this bound; the service's 422) instead of painting for seconds.
COLOR_MAX_TEXT_WORK = 64 * 1024 * 1024
#: Parsed colour glyphs (paint trees, PNG bytes) and painted colour rasters (premultiplied RGBA8).
COLOR_GLYPH_CACHE_BYTES = CACHE_MEMORY_BYTES // 64
COLOR_RASTER_CACHE_BYTES = CACHE_MEMORY_BYTES // 16

# -- all cores (glyphmask.parallel) --------------------------------------------------------------------------

#: Sample-pixels (mask pixels x samples) of a glyph or path batch per thread before fill_batch, fill_packed and
#: the glyph cache's miss batches fan out to more cores (threads=None). Measured (2026-12-22, 2 cores): a fill
#: costs 1.6-3.7 ns per sample-pixel (16 px DejaVu batches, mask64-mask16), a hop to a helper thread and back
#: 23 us; so a thread gets 0.4-0.9 ms of work, 20x the hop. (16 px, 16 samples: about 100 glyphs a thread.)
PARALLEL_FILL_WORK = 250_000
#: (primitive, tile) entries of a scene per thread before its tile rows are shaded on more cores (threads=None).
#: Measured (2026-12-22, 2 cores, bench/scene.py's random triangles, 16 px tiles): 2.5-8 us of shading per
#: entry (1k triangles: 6k entries; 10k: 59k), so a thread gets 5 ms or more, 200x the 23 us hop.
PARALLEL_SCENE_WORK = 2_000
