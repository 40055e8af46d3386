// Renders: the paper's false colour and viridis at known points, legend ticks, the bitmap font,
// PNG round trips, orthographic views of a sphere and the mannequin (framing, orientation, colours,
// colour bar, title, front/back mirror), and the PLY with vertex colours read back.
#include <gtest/gtest.h>
#include <unistd.h>

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "engine/geometry/mannequin.hpp"
#include "engine/geometry/mesh_io.hpp"
#include "engine/render/bitmap_font.hpp"
#include "engine/render/render.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::render {
namespace {

namespace fs = std::filesystem;
using geometry::Mesh;

std::vector<double> z_values(const Mesh& mesh, double offset_m = 0) {
  std::vector<double> v;
  for (const auto& p : mesh.positions_m) v.push_back(p[2] - offset_m);
  return v;
}

bool same(Rgb8 a, Rgb8 b, int tolerance = 0) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(a[c]) - int(b[c])) > tolerance) return false;
  return true;
}

// ---------------------------------------------------------------- colour maps

TEST(ColourMap, PaperBandsAtTheirEdgesOnThe0To255Scale) {
  // scale_max 255: a value is its level.
  EXPECT_EQ(colour_of(ColourMap::paper, 0, 255), kPaperBlue);
  EXPECT_EQ(colour_of(ColourMap::paper, 99, 255), kPaperBlue);
  EXPECT_EQ(colour_of(ColourMap::paper, 100, 255), kPaperGreen);
  EXPECT_EQ(colour_of(ColourMap::paper, 101, 255), kPaperGreen);
  EXPECT_EQ(colour_of(ColourMap::paper, 199, 255), kPaperGreen);
  EXPECT_EQ(colour_of(ColourMap::paper, 200, 255), kPaperGreen);
  EXPECT_EQ(colour_of(ColourMap::paper, 201, 255), kPaperRed);
  EXPECT_EQ(colour_of(ColourMap::paper, 255, 255), kPaperRed);
  EXPECT_EQ(kPaperBlue, (Rgb8{0, 0, 255}));
  EXPECT_EQ(kPaperGreen, (Rgb8{0, 255, 0}));
  EXPECT_EQ(kPaperRed, (Rgb8{255, 0, 0}));
}

TEST(ColourMap, PaperScalesDoseLinearlyToLevelsAndClamps) {
  const double max_jm2 = 510;  // level = dose / 2
  EXPECT_EQ(paper_level(198, max_jm2), 99);
  EXPECT_EQ(paper_level(200, max_jm2), 100);
  EXPECT_EQ(paper_level(402, max_jm2), 201);
  EXPECT_EQ(paper_level(99.4, 255), 99);  // rounded to the nearest level
  EXPECT_EQ(paper_level(99.6, 255), 100);
  EXPECT_EQ(paper_level(1e6, 255), 255);
  EXPECT_EQ(paper_level(-5, 255), 0);
  EXPECT_EQ(colour_of(ColourMap::paper, 402, max_jm2), kPaperRed);
  EXPECT_EQ(colour_of(ColourMap::paper, std::nan(""), max_jm2), kNoDataGrey);
  EXPECT_EQ(colour_of(ColourMap::viridis, std::nan(""), max_jm2), kNoDataGrey);
}

TEST(ColourMap, ViridisEndpointsAndMidpointAreThePublishedTable) {
  // matplotlib: viridis(0) = (0.267004, 0.004874, 0.329415) = #440154, viridis(0.5) = entry 128 =
  // (0.127568, 0.566949, 0.550556) = #21918c, viridis(1) = (0.993248, 0.906157, 0.143936) = #fde725.
  EXPECT_EQ(colour_of(ColourMap::viridis, 0, 300), (Rgb8{68, 1, 84}));
  EXPECT_EQ(colour_of(ColourMap::viridis, 150, 300), (Rgb8{33, 145, 140}));
  EXPECT_EQ(colour_of(ColourMap::viridis, 300, 300), (Rgb8{253, 231, 37}));
  EXPECT_EQ(colour_of(ColourMap::viridis, 900, 300), (Rgb8{253, 231, 37}));  // clamped
  EXPECT_EQ(viridis_entry(128), (Rgb8{33, 145, 140}));
  // matplotlib's lookup: floor(256 t); t just below 0.5 is entry 127.
  EXPECT_EQ(colour_of(ColourMap::viridis, 0.499, 1), viridis_entry(127));
}

TEST(ColourMap, ViridisLightnessRisesMonotonically) {
  // The point of a perceptual map: luminance increases with the value (a wrongly typed entry breaks it).
  double previous = -1;
  for (int i = 0; i < 256; ++i) {
    const Rgb8 c = viridis_entry(i);
    const double luma = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    EXPECT_GT(luma, previous - 0.6) << "entry " << i;  // 8-bit rounding may tie neighbours
    if (i % 8 == 0) {
      EXPECT_GT(luma, previous) << "entry " << i;
      previous = luma;
    }
  }
}

TEST(ColourMap, LegendTicksAreRoundStepsOrThePaperBandEdges) {
  auto labels = [](const std::vector<LegendTick>& ticks) {
    std::vector<std::string> out;
    for (const auto& t : ticks) out.push_back(t.label);
    return out;
  };
  EXPECT_EQ(labels(legend_ticks(ColourMap::viridis, 347)), (std::vector<std::string>{"0", "100", "200", "300", "347"}));
  EXPECT_EQ(labels(legend_ticks(ColourMap::viridis, 1000)), (std::vector<std::string>{"0", "200", "400", "600", "800", "1000"}));
  EXPECT_EQ(labels(legend_ticks(ColourMap::viridis, 0.87)),
            (std::vector<std::string>{"0.0", "0.2", "0.4", "0.6", "0.8", "0.87"}));
  const auto paper = legend_ticks(ColourMap::paper, 255);
  ASSERT_EQ(paper.size(), 4u);
  EXPECT_DOUBLE_EQ(paper[1].value, 100);
  EXPECT_DOUBLE_EQ(paper[2].value, 200);
  EXPECT_EQ(labels(paper), (std::vector<std::string>{"0", "100", "200", "255"}));
  EXPECT_TRUE(legend_ticks(ColourMap::viridis, 0).empty());
  EXPECT_EQ(default_scale_max(std::vector<double>{0, 0}), 1.0);
  EXPECT_EQ(default_scale_max(std::vector<double>{3, std::nan(""), 7}), 7.0);
}

TEST(ColourMap, NamesParseAndUnknownOnesAreErrors) {
  EXPECT_EQ(*parse_colour_map("paper"), ColourMap::paper);
  EXPECT_EQ(*parse_colour_map("viridis"), ColourMap::viridis);
  auto bad = parse_colour_map("jet");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("jet"), std::string::npos);
}

// ---------------------------------------------------------------- font and PNG

TEST(BitmapFont, CoversDigitsLettersAndTheSymbolsOfLabels) {
  for (char32_t c = U'0'; c <= U'9'; ++c) EXPECT_TRUE(has_glyph(c));
  for (char32_t c = U'A'; c <= U'Z'; ++c) EXPECT_TRUE(has_glyph(c));
  for (char32_t c = U'a'; c <= U'z'; ++c) EXPECT_TRUE(has_glyph(c));
  for (char32_t c : std::u32string(U".-/%:\u00b2() ")) EXPECT_TRUE(has_glyph(c)) << int(c);
  EXPECT_FALSE(has_glyph(U'\u20ac'));
  EXPECT_EQ(text_width_px("J/m\u00b2", 1), 4 * kGlyphAdvancePx - 1);  // the UTF-8 "²" is one glyph
  EXPECT_EQ(text_width_px("", 3), 0);
}

// Letters a reader confuses at a glance differ in enough pixels: "group" read "sroup" and "legs"
// "less" in the monthly plot when 'g' and 's' differed by three of 35.
TEST(BitmapFont, TheLetterGStandsApartFromSAndTheOtherDescenders) {
  const Rgb8 white{255, 255, 255}, ink{0, 0, 0};
  auto pixels = [&](std::string_view letter) {
    Image im(kGlyphWidthPx, kGlyphHeightPx, white);
    draw_text(im, 0, 0, letter, ink, 1);
    return im.rgb;
  };
  for (auto [other, least] : {std::pair{"s", 8}, {"q", 8}, {"y", 4}}) {
    const auto pg = pixels("g"), po = pixels(other);
    int differ = 0;
    for (std::size_t i = 0; i < pg.size(); i += 3) differ += pg[i] != po[i];
    EXPECT_GE(differ, least) << "g against " << other;
  }
}

TEST(BitmapFont, InkStaysInTheTextBoxAndScales) {
  const Rgb8 white{255, 255, 255}, ink{0, 0, 0};
  for (int scale : {1, 2, 3}) {
    Image im(400, 60, white);
    const std::string text = "Dose 12.5 J/m\u00b2 (50%)";
    draw_text(im, 10, 20, text, ink, scale);
    int inked = 0, outside = 0;
    for (int y = 0; y < im.height_px; ++y)
      for (int x = 0; x < im.width_px; ++x) {
        if (im.at(x, y) != ink) continue;
        ++inked;
        const bool in_box = x >= 10 && x < 10 + text_width_px(text, scale) && y >= 20 && y < 20 + text_height_px(scale);
        outside += in_box ? 0 : 1;
      }
    EXPECT_GT(inked, 100 * scale * scale);
    EXPECT_EQ(outside, 0);
  }
}

TEST(Png, EncodesAndDecodesEveryPixel) {
  Image im(37, 23, {10, 20, 30});
  for (int y = 0; y < im.height_px; ++y)
    for (int x = 0; x < im.width_px; ++x) im.set(x, y, {std::uint8_t(x * 7), std::uint8_t(y * 11), std::uint8_t(x ^ y)});
  auto png = encode_png(im);
  ASSERT_TRUE(png) << png.message();
  EXPECT_EQ(png->substr(1, 3), "PNG");
  auto back = decode_png(*png);
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->width_px, 37);
  EXPECT_EQ(back->height_px, 23);
  EXPECT_EQ(back->rgb, im.rgb);
  EXPECT_FALSE(decode_png("not a png at all"));
  EXPECT_FALSE(encode_png(Image{}));
}

// ---------------------------------------------------------------- views of a sphere

class SphereRender : public ::testing::Test {
 protected:
  // Radius 0.5 m standing on the ground, centre at z = 1 (about 2,562 vertices).
  Mesh sphere = geometry::testing::icosphere(4, 0.5, {0, 0, 1});
  BodyRenderOptions small{.width_px = 160, .height_px = 160, .supersample = true, .threads = 2};
};

// Rows and columns of the image that are not the background.
struct Extent {
  int x0 = 1 << 30, x1 = -1, y0 = 1 << 30, y1 = -1;
};
Extent body_extent(const Image& im, int x_begin, int x_end, int y_begin, int y_end, Rgb8 bg) {
  Extent e;
  for (int y = y_begin; y < y_end; ++y)
    for (int x = x_begin; x < x_end; ++x)
      if (im.at(x, y) != bg) e.x0 = std::min(e.x0, x), e.x1 = std::max(e.x1, x), e.y0 = std::min(e.y0, y), e.y1 = std::max(e.y1, y);
  return e;
}

TEST_F(SphereRender, FrontViewIsFramedWithBackgroundAroundAndHighValuesOnTop) {
  auto r = BodyRenderer::create(sphere, 2);
  ASSERT_TRUE(r) << r.message();
  const auto values = z_values(sphere, 0.5);  // 0 at the bottom of the sphere, 1 at its top
  const auto colours = vertex_colours(values, ColourMap::paper, 1.0);
  const View v[] = {View::front};
  const Image im = r->render(View::front, colours, small, r->fit_metres_per_pixel(v, 160, 160));
  const Rgb8 bg = background_colour(false);
  EXPECT_EQ(im.at(0, 0), bg);
  EXPECT_EQ(im.at(159, 159), bg);
  EXPECT_EQ(im.at(3, 80), bg);
  const Extent e = body_extent(im, 0, 160, 0, 160, bg);
  // The sphere spans 90 % of the image (144 px), centred.
  EXPECT_NEAR(e.y1 - e.y0 + 1, 144, 2);
  EXPECT_NEAR(e.x1 - e.x0 + 1, 144, 2);
  EXPECT_NEAR((e.x0 + e.x1) / 2.0, 79.5, 1.0);
  // Paper colours under the headlight: red (high) near the top, blue (low) near the bottom, green between.
  const Rgb8 top = im.at(80, e.y0 + 12), middle = im.at(80, 80), bottom = im.at(80, e.y1 - 12);
  EXPECT_GT(top[0], 100);
  EXPECT_EQ(top[1], 0);
  EXPECT_EQ(top[2], 0);
  EXPECT_EQ(middle[0], 0);
  EXPECT_GT(middle[1], 240);  // facing the headlight: full shade
  EXPECT_GT(bottom[2], 100);
  EXPECT_EQ(bottom[0], 0);
  EXPECT_EQ(bottom[1], 0);
}

TEST_F(SphereRender, FrontShowsTheBodysRightOnTheImagesLeft) {
  auto r = BodyRenderer::create(sphere, 2);
  ASSERT_TRUE(r);
  std::vector<double> x;
  for (const auto& p : sphere.positions_m) x.push_back(p[0] + 0.5);  // high on the body's right (+x)
  const auto colours = vertex_colours(x, ColourMap::paper, 1.0);
  const double mpp = r->fit_metres_per_pixel(all_views(), 160, 160);
  const Image front = r->render(View::front, colours, small, mpp);
  const Image back = r->render(View::back, colours, small, mpp);
  EXPECT_GT(front.at(30, 80)[0], 100);   // image left: red (+x)
  EXPECT_GT(front.at(130, 80)[2], 100);  // image right: blue (-x)
  EXPECT_GT(back.at(130, 80)[0], 100);   // from behind the body's right is on the right
  // Top view: +y (the front) at the top of the image; value = y.
  std::vector<double> y;
  for (const auto& p : sphere.positions_m) y.push_back(p[1] + 0.5);
  const Image top = r->render(View::top, vertex_colours(y, ColourMap::paper, 1.0), small, mpp);
  EXPECT_GT(top.at(80, 30)[0], 100);
  EXPECT_GT(top.at(80, 130)[2], 100);
  // Left view (from -x): the body faces +y, which is the image's left.
  const Image left = r->render(View::left, vertex_colours(y, ColourMap::paper, 1.0), small, mpp);
  EXPECT_GT(left.at(30, 80)[0], 100);
  EXPECT_GT(left.at(130, 80)[2], 100);
}

// Fraction of pixels of `a` that differ (by more than `tolerance` in a channel) from `b` mirrored left-right.
double mirror_mismatch(const Image& a, const Image& b, int tolerance) {
  long differ = 0;
  for (int y = 0; y < a.height_px; ++y)
    for (int x = 0; x < a.width_px; ++x) differ += same(a.at(x, y), b.at(a.width_px - 1 - x, y), tolerance) ? 0 : 1;
  return double(differ) / (a.width_px * a.height_px);
}

TEST_F(SphereRender, FrontAndBackMirrorEachOtherForAFrontBackSymmetricField) {
  auto r = BodyRenderer::create(sphere, 2);
  ASSERT_TRUE(r);
  const View fb[] = {View::front, View::back};
  const double mpp = r->fit_metres_per_pixel(fb, 160, 160);
  const auto z = vertex_colours(z_values(sphere, 0.5), ColourMap::viridis, 1.0);
  EXPECT_LT(mirror_mismatch(r->render(View::front, z, small, mpp), r->render(View::back, z, small, mpp), 2), 0.002);
  // Control: a field that differs front to back (value = y) does not mirror.
  std::vector<double> y;
  for (const auto& p : sphere.positions_m) y.push_back(p[1] + 0.5);
  const auto yc = vertex_colours(y, ColourMap::viridis, 1.0);
  EXPECT_GT(mirror_mismatch(r->render(View::front, yc, small, mpp), r->render(View::back, yc, small, mpp), 2), 0.3);
}

TEST_F(SphereRender, SupersamplingBlendsTheSilhouetteOnly) {
  auto r = BodyRenderer::create(sphere, 1);
  ASSERT_TRUE(r);
  const std::vector<Rgb8> grey(sphere.vertex_count(), Rgb8{100, 100, 100});
  const View v[] = {View::front};
  const double mpp = r->fit_metres_per_pixel(v, 160, 160);
  BodyRenderOptions hard = small;
  hard.supersample = false;
  const Image aa = r->render(View::front, grey, small, mpp), one = r->render(View::front, grey, hard, mpp);
  // Without supersampling every pixel is background or body (at most 100 grey under the headlight);
  // with it, silhouette pixels mix the two.
  auto mixed = [](const Image& im) {
    int n = 0;
    for (int y = 0; y < im.height_px; ++y)
      for (int x = 0; x < im.width_px; ++x) n += im.at(x, y)[0] > 110 && im.at(x, y)[0] < 250 ? 1 : 0;
    return n;
  };
  EXPECT_EQ(mixed(one), 0);
  EXPECT_GT(mixed(aa), 100);
}

// ---------------------------------------------------------------- figures (PNG)

TEST_F(SphereRender, DosePngHasTheLayoutSizeColourBarTicksAndTitle) {
  const auto dose = z_values(sphere, 0.5);  // 0..1 "J/m²"
  DoseRenderOptions o{.view = "front", .colour_map = ColourMap::viridis, .scale_max_jm2 = 1.0,
                      .title = "sphere, day 1", .width_px = 200, .height_px = 400, .threads = 2};
  auto png = render_dose_png(sphere, dose, o);
  ASSERT_TRUE(png) << png.message();
  auto im = decode_png(*png);
  ASSERT_TRUE(im) << im.message();
  const FigureLayout l = figure_layout(1, 200, 400);
  EXPECT_EQ(im->width_px, l.width_px);
  EXPECT_EQ(im->height_px, l.height_px);
  EXPECT_EQ(l.width_px, 200 + l.bar_panel_width_px);
  const Rgb8 bg = background_colour(false), fg = foreground_colour(false);
  // Colour bar: viridis(1) just below its top, viridis(0) at its bottom, exact (no shading).
  const int bar_x = l.bar_x_px + l.bar_width_px / 2;
  EXPECT_TRUE(same(im->at(bar_x, l.bar_top_px), viridis_entry(255)));
  EXPECT_TRUE(same(im->at(bar_x, l.bar_bottom_px), viridis_entry(0)));
  EXPECT_TRUE(same(im->at(bar_x, (l.bar_top_px + l.bar_bottom_px) / 2), viridis_entry(128), 0) ||
              same(im->at(bar_x, (l.bar_top_px + l.bar_bottom_px) / 2), viridis_entry(127), 0));
  // Tick labels: ink to the right of the bar.
  int label_ink = 0;
  for (int y = l.bar_top_px - 8; y <= l.bar_bottom_px + 8; ++y)
    for (int x = l.bar_x_px + l.bar_width_px + 2; x < l.width_px; ++x) label_ink += im->at(x, y) == fg ? 1 : 0;
  EXPECT_GT(label_ink, 100);
  // Title band: ink with a title, none without.
  auto title_ink = [&](const Image& figure) {
    int n = 0;
    for (int y = 0; y < l.title_height_px; ++y)
      for (int x = 0; x < figure.width_px; ++x) n += figure.at(x, y) == fg ? 1 : 0;
    return n;
  };
  EXPECT_GT(title_ink(*im), 100);
  o.title.clear();
  auto untitled = decode_png(*render_dose_png(sphere, dose, o));
  ASSERT_TRUE(untitled);
  EXPECT_EQ(title_ink(*untitled), 0);
  // The body, high on top: viridis yellow-green near the top of the sphere, purple near its bottom.
  // Between the view's caption and the row of its side words ("right", "left") at the bottom.
  const Extent e = body_extent(*im, 0, 200, l.title_height_px + 12 * l.text_scale, l.height_px - 12 * l.text_scale, bg);
  ASSERT_GT(e.y1, e.y0);
  const Rgb8 top = im->at(100, e.y0 + 10), bottom = im->at(100, e.y1 - 10);
  EXPECT_GT(int(top[1]), int(top[2]) + 60);
  EXPECT_GT(int(bottom[2]), int(bottom[1]) + 30);
  EXPECT_EQ(im->at(2, l.height_px - 3), bg);
}

// Issue 27: the dashboard's bare maps (/map.png) carry the figures' view labels when asked.
TEST_F(SphereRender, BareViewsWithLabelsAreTheBareViewsWithEachViewsLabels) {
  const auto dose = z_values(sphere, 0.5);
  DoseRenderOptions o{.view = "front_back", .scale_max_jm2 = 1.0, .title = {}, .width_px = 120, .height_px = 240, .threads = 2,
                      .bare = true};
  auto plain = decode_png(*render_dose_png(sphere, dose, o));
  o.bare_view_labels = true;
  auto labelled = decode_png(*render_dose_png(sphere, dose, o));
  ASSERT_TRUE(plain && labelled);
  ASSERT_EQ(labelled->width_px, 240);
  Image expected = *plain;
  const int scale = figure_layout(2, 120, 240).text_scale;
  draw_view_labels(expected, View::front, 0, 0, 120, 240, foreground_colour(false), scale);
  draw_view_labels(expected, View::back, 120, 0, 120, 240, foreground_colour(false), scale);
  EXPECT_EQ(labelled->rgb, expected.rgb);
  EXPECT_NE(labelled->rgb, plain->rgb);
}

TEST_F(SphereRender, FrontBackPngIsTwoViewsWideAndDarkBackgroundWorks) {
  const auto dose = z_values(sphere, 0.5);
  const DoseRenderOptions o{.view = "front_back", .colour_map = ColourMap::paper, .title = "pair",
                            .width_px = 120, .height_px = 240, .dark_background = true, .threads = 2};
  auto im = decode_png(*render_dose_png(sphere, dose, o));
  ASSERT_TRUE(im);
  const FigureLayout l = figure_layout(2, 120, 240);
  EXPECT_EQ(im->width_px, 240 + l.bar_panel_width_px);
  EXPECT_EQ(im->height_px, l.height_px);
  EXPECT_EQ(im->at(1, l.height_px - 2), background_colour(true));
  EXPECT_EQ(im->at(121, l.height_px - 2), background_colour(true));
  // Both views show the body: non-background at the centre of each.
  EXPECT_NE(im->at(60, l.title_height_px + 120), background_colour(true));
  EXPECT_NE(im->at(180, l.title_height_px + 120), background_colour(true));
}

TEST(DosePng, InputErrorsAreReported) {
  const Mesh s = geometry::testing::icosphere(2, 0.5, {0, 0, 1});
  const std::vector<double> short_dose(s.vertex_count() - 1, 1.0), dose(s.vertex_count(), 1.0);
  auto a = render_dose_png(s, short_dose, {});
  ASSERT_FALSE(a);
  EXPECT_NE(a.message().find(std::to_string(s.vertex_count() - 1) + " doses"), std::string::npos);
  DoseRenderOptions side;
  side.view = "side";
  auto b = render_dose_png(s, dose, side);
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find("'side'"), std::string::npos);
  DoseRenderOptions tiny;
  tiny.width_px = 4;
  EXPECT_FALSE(render_dose_png(s, dose, tiny));
  EXPECT_THROW(dose_ply(s, short_dose, ColourMap::paper, 0), std::invalid_argument);
}

// ---------------------------------------------------------------- mannequin and PLY

fs::path artefact_dir() {
  fs::path d(UVDOSE_ARTEFACT_DIR);
  fs::create_directories(d);
  return d;
}

TEST(MannequinRender, HeadIsHighAndFeetLowAndTheFigureIsSavedAsAnArtefact) {
  auto body = geometry::make_mannequin({.posture = geometry::Posture::standing, .target_vertices = 8000, .threads = 2});
  ASSERT_TRUE(body) << body.message();
  const auto dose = z_values(*body);  // "dose" = height, 0 at the soles
  for (ColourMap map : {ColourMap::viridis, ColourMap::paper}) {
    const DoseRenderOptions o{.view = "front_back", .colour_map = map,
                              .title = std::string("mannequin, value = height (") + std::string(to_string(map)) + ")",
                              .units = "m", .threads = 2};
    auto png = render_dose_png(*body, dose, o);
    ASSERT_TRUE(png) << png.message();
    ASSERT_TRUE(write_bytes((artefact_dir() / ("render_mannequin_front_back_" + std::string(to_string(map)) + ".png")).string(), *png));
    auto im = decode_png(*png);
    ASSERT_TRUE(im);
    const FigureLayout l = figure_layout(2, 400, 800);
    ASSERT_EQ(im->width_px, l.width_px);
    const Rgb8 bg = background_colour(false);
    const Extent e =
        body_extent(*im, 0, 400, l.title_height_px + 12 * l.text_scale, l.height_px - 12 * l.text_scale, bg);
    ASSERT_GT(e.y1 - e.y0, 600);  // a 1.75 m body over 90 % of 800 px
    // The head (top rows) and a foot (bottom rows): the middle of the first run of body pixels in
    // the row, away from the anti-aliased silhouette.
    auto first_run_middle = [&](int y) {
      int x = e.x0;
      while (x <= e.x1 && im->at(x, y) == bg) ++x;
      int end = x;
      while (end <= e.x1 && im->at(end, y) != bg) ++end;
      return im->at((x + end - 1) / 2, y);
    };
    const Rgb8 head = first_run_middle(e.y0 + 8), feet = first_run_middle(e.y1 - 3);
    if (map == ColourMap::paper) {
      EXPECT_GT(head[0], 60);
      EXPECT_LT(head[2], 30);
      EXPECT_GT(feet[2], 60);
      EXPECT_LT(feet[0], 30);
    } else {
      EXPECT_GT(int(head[1]), int(head[2]) + 40);
      EXPECT_GT(int(feet[2]), int(feet[1]));
    }
  }
}

TEST(DosePly, StringParsesBackWithItsVerticesAndColours) {
  const Mesh s = geometry::testing::icosphere(3, 0.5, {0, 0, 1});
  const auto dose = z_values(s);  // 0.5 .. 1.5; scale max = 1.5
  const std::string ply = dose_ply(s, dose, ColourMap::paper, 0);
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(ply.find("property uchar red"), std::string::npos);
  EXPECT_NE(ply.find("property float quality"), std::string::npos);
  // The project's loader: same vertex count (assimp splits vertices per face; finish_mesh merges them).
  const fs::path path = fs::temp_directory_path() / ("uvdose_render_test_" + std::to_string(getpid()) + ".ply");
  std::ofstream(path, std::ios::binary) << ply;
  auto loaded = geometry::load_mesh(path.string());
  fs::remove(path);
  ASSERT_TRUE(loaded) << loaded.message();
  EXPECT_EQ(loaded->vertex_count(), s.vertex_count());
  EXPECT_EQ(loaded->triangles.size(), s.triangles.size());
  // assimp reads the colours: each vertex has the colour its height predicts.
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(ply.data(), ply.size(), 0, "ply");
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_GE(scene->mNumMeshes, 1u);
  const aiMesh* m = scene->mMeshes[0];
  ASSERT_NE(m->mColors[0], nullptr);
  int reds = 0, blues = 0;
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    const Rgb8 expect = colour_of(ColourMap::paper, m->mVertices[i].z, default_scale_max(dose));
    const aiColor4D& c = m->mColors[0][i];
    const Rgb8 got{std::uint8_t(std::lround(c.r * 255)), std::uint8_t(std::lround(c.g * 255)), std::uint8_t(std::lround(c.b * 255))};
    ASSERT_EQ(got, expect) << "vertex " << i << " at z " << m->mVertices[i].z;
    reds += got == kPaperRed, blues += got == kPaperBlue;
  }
  EXPECT_GT(reds, 0);
  EXPECT_GT(blues, 0);
  // The file writer gives the same bytes.
  const fs::path file = fs::temp_directory_path() / ("uvdose_render_test_file_" + std::to_string(getpid()) + ".ply");
  ASSERT_TRUE(write_dose_ply(s, dose, ColourMap::paper, 0, file.string()));
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(file);
  EXPECT_EQ(bytes, ply);
}

// Issue 27: a map without zone names still says which side is the body's right. A front view
// shows the body's right on the image's left (the camera faces the body), a back view the other
// way round; side views are named as sides.
TEST(ViewLabels, FrontAndBackSpellTheBodysSidesWhereTheyAre) {
  const Rgb8 white{255, 255, 255}, black{0, 0, 0};
  const int w = 200, h = 300, scale = 1;
  const int y = h - text_height_px(scale) - 4;
  const auto expected = [&](const std::string& caption, const std::string& at_left, const std::string& at_right) {
    Image im(w, h, white);
    draw_text(im, 4, 4, caption, black, scale);
    if (!at_left.empty()) draw_text(im, 4, y, at_left, black, scale);
    if (!at_right.empty()) draw_text(im, w - 4 - text_width_px(at_right, scale), y, at_right, black, scale);
    return im.rgb;
  };
  for (const auto& [view, caption, at_left, at_right] :
       {std::tuple{View::front, "front", "right", "left"}, std::tuple{View::back, "back", "left", "right"},
        std::tuple{View::left, "left side", "", ""}, std::tuple{View::right, "right side", "", ""}}) {
    Image im(w, h, white);
    draw_view_labels(im, view, 0, 0, w, h, black, scale);
    EXPECT_EQ(im.rgb, expected(caption, at_left, at_right)) << caption;
  }
}

}  // namespace
}  // namespace uvdose::render
