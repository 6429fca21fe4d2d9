#include "mogras/io/bvh.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <system_error>
#include <vector>

#include "mogras/core/angles.hpp"
#include "mogras/core/error.hpp"
#include "mogras/io/mesh_io.hpp"
#include "text_scan.hpp"

namespace mogras::io {

namespace {

using detail::is_space;
using detail::quote;

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const char x = a[i] >= 'A' && a[i] <= 'Z' ? static_cast<char>(a[i] - 'A' + 'a') : a[i];
    const char y = b[i] >= 'A' && b[i] <= 'Z' ? static_cast<char>(b[i] - 'A' + 'a') : b[i];
    if (x != y) return false;
  }
  return true;
}

// A finite number; accepts a leading '+' and forms like ".5" and "-0.".
bool parse_number(std::string_view tok, double& out) {
  if (tok.size() > 1 && tok[0] == '+' && tok[1] != '-') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const char* e = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), e, out);
  if (r.ptr != e) return false;
  if (r.ec == std::errc::result_out_of_range) {  // underflow: the tiny value or 0
    out = std::strtod(std::string(tok).c_str(), nullptr);
    if (!(std::abs(out) < 1.0)) return false;
  } else if (r.ec != std::errc()) {
    return false;
  }
  return std::isfinite(out);
}

bool parse_count(std::string_view tok, long long& out) {
  const char* e = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), e, out);
  return !tok.empty() && r.ptr == e && r.ec == std::errc();
}

bool parse_channel(std::string_view tok, BvhChannel& c) {
  static constexpr std::string_view names[6] = {"Xposition", "Yposition", "Zposition",
                                                "Xrotation", "Yrotation", "Zrotation"};
  for (int i = 0; i < 6; ++i)
    if (iequals(tok, names[i])) {
      c = static_cast<BvhChannel>(i);
      return true;
    }
  return false;
}

class BvhParser {
 public:
  BvhParser(std::string source, std::string_view text) : text_(text) {
    bvh_.source = std::move(source);
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
  }

  Bvh run() {
    std::string_view tok;
    if (!next(tok)) fail("expected HIERARCHY, the file is empty");
    if (!iequals(tok, "HIERARCHY")) fail("expected HIERARCHY, found " + quote(tok));
    bool any_root = false;
    for (;;) {
      if (!next(tok)) fail("expected ROOT or MOTION, found the end of the file (missing MOTION)");
      if (iequals(tok, "ROOT")) {
        joint(-1);
        any_root = true;
      } else if (iequals(tok, "MOTION")) {
        if (!any_root) fail("expected a ROOT joint before MOTION");
        break;
      } else if (tok == "}") {
        fail("unexpected '}' (unbalanced braces: no joint is open)");
      } else {
        fail("expected ROOT or MOTION, found " + quote(tok));
      }
    }
    motion();
    return std::move(bvh_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { fail_at(tok_line_, what); }
  [[noreturn]] void fail_at(int line, const std::string& what) const {
    throw InputError(bvh_.source, "line " + std::to_string(line), what);
  }

  // Next blank-separated token (across lines); false at the end.
  bool next(std::string_view& tok) {
    while (pos_ < text_.size() && (is_space(text_[pos_]) || text_[pos_] == '\n')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    tok_line_ = line_;
    if (pos_ >= text_.size()) return false;
    const std::size_t b = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '\n') ++pos_;
    tok = text_.substr(b, pos_ - b);
    return true;
  }

  // The rest of the current line, trimmed (a joint name, which may contain spaces).
  std::string_view rest_of_line() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
    const std::size_t b = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::string_view s = text_.substr(b, pos_ - b);
    while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    return s;
  }

  void expect(std::string_view want, const std::string& context) {
    std::string_view tok;
    if (!next(tok))
      fail("expected '" + std::string(want) + "' " + context + ", found the end of the file");
    if (!iequals(tok, want))
      fail("expected '" + std::string(want) + "' " + context + ", found " + quote(tok));
  }

  double number(const std::string& what) {
    std::string_view tok;
    if (!next(tok)) fail("expected " + what + ", found the end of the file");
    double v = 0;
    if (!parse_number(tok, v)) fail("expected " + what + " (a finite number), found " + quote(tok));
    return v;
  }

  Vec3d offset(const std::string& owner) {
    Vec3d o;
    for (int i = 0; i < 3; ++i)
      o[i] = number("OFFSET " + std::string(1, "xyz"[i]) + " of " + owner);
    return o;
  }

  // After ROOT/JOINT: name, '{', OFFSET, CHANNELS, children, '}'. The hierarchy is parsed
  // with an explicit stack of open joints, not by recursion, so no file can exhaust the call
  // stack; the nesting is still bounded as a plausibility check (real skeletons nest a few
  // dozen levels; SMPL-X's fingertips are 20).
  static constexpr std::size_t kMaxNesting = 256;
  struct OpenJoint {
    int index = 0, kw_line = 0;
    std::string owner;
  };

  // The header of a joint (its keyword just read): name, '{', OFFSET and CHANNELS.
  OpenJoint open_joint(int parent) {
    const int kw_line = tok_line_;
    std::string_view name = rest_of_line();
    bool brace_on_line = false;
    if (!name.empty() && name.back() == '{') {  // "JOINT Name {"
      name.remove_suffix(1);
      while (!name.empty() && is_space(name.back())) name.remove_suffix(1);
      brace_on_line = true;
    }
    if (name.empty()) fail_at(kw_line, "expected a joint name after ROOT/JOINT");
    // "JOINT A{ {" would name the joint "A{", which format_bvh writes as "JOINT A{" and the
    // next read takes for "A" and its brace (found by tests/fuzz/fuzz_bvh.cpp).
    if (name.back() == '{')
      fail_at(kw_line,
              "joint name " + quote(name) + " ends with '{' (one '{' may follow the name)");
    const std::string owner = "joint " + quote(name);
    BvhJoint j;
    j.name = std::string(name);
    j.parent = parent;
    j.line = kw_line;
    if (!brace_on_line) expect("{", "opening " + owner);
    expect("OFFSET", "in " + owner);
    j.offset = offset(owner);
    std::string_view tok;
    if (!next(tok)) fail("expected CHANNELS in " + owner + ", found the end of the file");
    if (!iequals(tok, "CHANNELS"))
      fail("expected CHANNELS in " + owner + " (after its OFFSET), found " + quote(tok));
    if (!next(tok)) fail("expected the channel count of " + owner + ", found the end of the file");
    long long n = 0;
    if (!parse_count(tok, n) || n < 0 || n > 64)
      fail("expected the channel count of " + owner + " (an integer 0..64), found " + quote(tok));
    bool has_position[3] = {false, false, false};
    for (long long i = 0; i < n; ++i) {
      if (!next(tok))
        fail("expected " + std::to_string(n) + " channel names for " + owner +
             ", found the end of the file");
      BvhChannel c{};
      if (!parse_channel(tok, c))
        fail(
            "expected a channel name (Xposition Yposition Zposition Xrotation Yrotation "
            "Zrotation) for " +
            owner + " (" + std::to_string(n) + " channels declared), found " + quote(tok));
      if (!is_rotation(c)) {
        if (has_position[channel_axis(c)])
          fail(std::string(channel_name(c)) + " appears twice in the channels of " + owner);
        has_position[channel_axis(c)] = true;
      }
      j.channels.push_back(c);
    }
    j.first_channel = bvh_.num_channels;
    bvh_.num_channels += static_cast<int>(n);
    const int index = static_cast<int>(bvh_.joints.size());
    bvh_.joints.push_back(std::move(j));
    return {index, kw_line, owner};
  }

  void joint(int parent) {
    std::vector<OpenJoint> open;
    open.push_back(open_joint(parent));
    std::string_view tok;
    while (!open.empty()) {
      const OpenJoint& top = open.back();
      if (!next(tok))
        fail_at(top.kw_line, "unbalanced braces: " + top.owner +
                                 " opened here is not closed by '}' "
                                 "before the end of the file");
      if (tok == "}") {
        open.pop_back();
      } else if (iequals(tok, "JOINT")) {
        if (open.size() >= kMaxNesting)
          fail_at(tok_line_, "joints nested more than " + std::to_string(kMaxNesting) +
                                 " levels deep; expected a skeleton hierarchy (real ones nest a "
                                 "few dozen levels)");
        const int parent_index = top.index;  // `top` dangles once the stack grows
        open.push_back(open_joint(parent_index));
      } else if (iequals(tok, "End")) {
        end_site(top.index, top.owner);
      } else if (iequals(tok, "MOTION")) {
        fail_at(top.kw_line, "unbalanced braces: " + top.owner +
                                 " opened here is not closed by '}' "
                                 "before MOTION");
      } else if (iequals(tok, "CHANNELS") || iequals(tok, "OFFSET")) {
        fail("expected JOINT, End Site or '}' in " + top.owner + ", found a second " + quote(tok));
      } else {
        fail("expected JOINT, End Site or '}' in " + top.owner + ", found " + quote(tok));
      }
    }
  }

  void end_site(int parent, const std::string& owner) {
    const int kw_line = tok_line_;
    std::string_view tok;
    if (!next(tok) || !iequals(tok, "Site")) fail_at(kw_line, "expected 'End Site' in " + owner);
    const std::string what = "the End Site of " + owner;
    std::string_view brace;
    if (!next(brace)) fail("expected '{' opening " + what + ", found the end of the file");
    if (brace != "{") fail("expected '{' opening " + what + ", found " + quote(brace));
    expect("OFFSET", "in " + what);
    BvhEndSite e;
    e.parent = parent;
    e.offset = offset(what);
    if (!next(tok))
      fail_at(kw_line, "unbalanced braces: " + what + " is not closed before the end of the file");
    if (tok != "}") {
      if (iequals(tok, "CHANNELS")) fail("an End Site has no CHANNELS (in " + what + ")");
      fail("expected '}' closing " + what + ", found " + quote(tok));
    }
    bvh_.end_sites.push_back(e);
  }

  // "Frames:" N or "Frames:N" or "Frames" ":" N; the same for "Time:".
  std::string_view labelled_value(std::string_view label, const std::string& context) {
    std::string_view tok;
    if (!next(tok))
      fail("expected '" + std::string(label) + ":' " + context + ", found the end of the file");
    if (tok.size() < label.size() || !iequals(tok.substr(0, label.size()), label))
      fail("expected '" + std::string(label) + ":' " + context + ", found " + quote(tok));
    std::string_view rest = tok.substr(label.size());
    if (rest.empty()) {
      if (!next(tok))
        fail("expected ':' after '" + std::string(label) + "', found the end of the file");
      rest = tok;
    }
    if (rest.empty() || rest[0] != ':')
      fail("expected ':' after '" + std::string(label) + "', found " + quote(rest));
    rest.remove_prefix(1);
    if (rest.empty()) {
      if (!next(tok))
        fail("expected a value after '" + std::string(label) + ":', found the end of the file");
      rest = tok;
    }
    return rest;
  }

  void motion() {
    std::string_view v = labelled_value("Frames", "after MOTION");
    const int frames_line = tok_line_;
    long long frames = 0;
    if (!parse_count(v, frames) || frames < 0 || frames > 100000000)
      fail("expected the frame count after 'Frames:' (a non-negative integer), found " + quote(v));
    expect("Frame", "(Frame Time:) after the frame count");
    v = labelled_value("Time", "after 'Frame'");
    double dt = 0;
    if (!parse_number(v, dt) || !(dt > 0))
      fail("expected a positive frame time in seconds after 'Frame Time:', found " + quote(v));
    bvh_.frame_time = dt;
    bvh_.num_frames = static_cast<int>(frames);
    if (!rest_of_line().empty())
      fail(
          "expected the end of the line after the frame time (frame values start on the next "
          "line)");
    const std::size_t nc = static_cast<std::size_t>(bvh_.num_channels);
    // The frame count is a claim: each value takes at least two bytes ("0 " or "0\n"), so
    // the bytes left bound the reservation (a wrong count is reported after the frames).
    const std::uint64_t left = text_.size() - std::min(pos_, text_.size());
    // Without channels the frame lines are empty and cannot be counted, so nothing checked
    // the claim: a 3 kB skeleton saying 'Frames: 100000000' made the clip library retarget
    // 10^8 frames (found by tests/fuzz/fuzz_bvh.cpp). Each empty frame still takes a line.
    if (nc == 0 && static_cast<std::uint64_t>(frames) > left + 1)
      fail_at(frames_line, "'Frames: " + std::to_string(frames) +
                               "' but the skeleton has no channels, so every frame is an empty "
                               "line, and only " +
                               std::to_string(left) + " bytes follow");
    const std::uint64_t claimed =
        std::min<std::uint64_t>(static_cast<std::uint64_t>(frames) * nc, left / 2 + 1);
    bvh_.values.reserve(static_cast<std::size_t>(claimed));
    long long read = 0;
    // Line-oriented from here: one non-blank line per frame.
    while (pos_ < text_.size()) {
      ++pos_;  // the '\n' ending the previous line
      ++line_;
      const std::size_t b = pos_;
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      const std::string_view line = text_.substr(b, pos_ - b);
      detail::Tokens t(line);
      std::string_view tok;
      if (!t.next(tok)) continue;  // blank
      if (read == frames)
        fail_at(line_, "Frames count mismatch: 'Frames: " + std::to_string(frames) +
                           "' but there are more frame lines (frame " + std::to_string(read) +
                           " starts here)");
      std::size_t n = 0;
      do {
        double x = 0;
        if (!parse_number(tok, x))
          throw InputError(bvh_.source, frame_where(read),
                           "expected a finite number for value " + std::to_string(n + 1) +
                               ", found " + quote(tok));
        if (n < nc) bvh_.values.push_back(x);
        ++n;
      } while (t.next(tok));
      if (n != nc)
        throw InputError(bvh_.source, frame_where(read),
                         "expected " + std::to_string(nc) + " values (the channel count), found " +
                             std::to_string(n));
      ++read;
    }
    if (read != frames) {
      if (nc == 0 && read == 0) return;  // no channels: frame lines are empty
      fail_at(line_, "Frames count mismatch: 'Frames: " + std::to_string(frames) +
                         "' but the file has " + std::to_string(read) + " frame lines");
    }
  }

  std::string frame_where(long long f) const {
    return "frame " + std::to_string(f) + " (line " + std::to_string(line_) + ")";
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int tok_line_ = 1;
  Bvh bvh_;
};

void append_number(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

Mat3d axis_rotation(int axis, double degrees) {
  // (pi / 180) as one factor, not radians(): keeps every BVH conversion bit for bit.
  const double a = degrees * (kPi / 180.0);
  const double c = std::cos(a), s = std::sin(a);
  Mat3d R = Mat3d::Identity();
  const int i = (axis + 1) % 3, k = (axis + 2) % 3;
  R(i, i) = c;
  R(i, k) = -s;
  R(k, i) = s;
  R(k, k) = c;
  return R;
}

}  // namespace

std::string_view channel_name(BvhChannel c) {
  static constexpr std::string_view names[6] = {"Xposition", "Yposition", "Zposition",
                                                "Xrotation", "Yrotation", "Zrotation"};
  return names[static_cast<int>(c)];
}

std::span<const double> Bvh::frame(int f) const {
  MOGRAS_CHECK(f >= 0 && f < num_frames,
               source << ": frame " << f << " out of range (0.." << num_frames - 1 << ")");
  const auto nc = static_cast<std::size_t>(num_channels);
  return std::span<const double>(values).subspan(static_cast<std::size_t>(f) * nc, nc);
}

int Bvh::find_joint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

Bvh parse_bvh(std::string_view text, const std::string& source) {
  return BvhParser(source, text).run();
}

Bvh read_bvh(const std::filesystem::path& path) {
  const FileBytes bytes = read_file_bytes(path);
  return parse_bvh(bytes.view(), path.string());
}

std::string format_bvh(const Bvh& bvh) {
  std::string out = "HIERARCHY\n";
  std::vector<int> depth(bvh.joints.size(), 0);
  std::vector<std::vector<int>> end_sites(bvh.joints.size());
  for (std::size_t e = 0; e < bvh.end_sites.size(); ++e)
    end_sites[static_cast<std::size_t>(bvh.end_sites[e].parent)].push_back(static_cast<int>(e));
  auto indent = [&](int d) { out.append(static_cast<std::size_t>(d), '\t'); };
  auto vec = [&](const Vec3d& v) {
    for (int i = 0; i < 3; ++i) {
      out += ' ';
      append_number(out, v[i]);
    }
    out += '\n';
  };
  // Joints are in depth-first order, so a joint's block closes when the next joint is not
  // its descendant: keep a stack of open joints.
  std::vector<int> open;
  auto close_to = [&](int parent) {
    while (!open.empty() && open.back() != parent) {
      const int j = open.back();
      const int d = static_cast<int>(open.size()) - 1;
      for (int e : end_sites[static_cast<std::size_t>(j)]) {
        indent(d + 1);
        out += "End Site\n";
        indent(d + 1);
        out += "{\n";
        indent(d + 2);
        out += "OFFSET";
        vec(bvh.end_sites[static_cast<std::size_t>(e)].offset);
        indent(d + 1);
        out += "}\n";
      }
      indent(d);
      out += "}\n";
      open.pop_back();
    }
  };
  for (std::size_t i = 0; i < bvh.joints.size(); ++i) {
    const BvhJoint& j = bvh.joints[i];
    close_to(j.parent);
    MOGRAS_CHECK(j.parent < 0 || (!open.empty() && open.back() == j.parent),
                 bvh.source << ": joints are not in depth-first order at " << j.name);
    const int d = static_cast<int>(open.size());
    // What parse_bvh reads back as this name: the rest of the line, trimmed, without a '{'.
    MOGRAS_CHECK(!j.name.empty() && j.name.find('\n') == std::string::npos &&
                     !is_space(j.name.front()) && !is_space(j.name.back()) && j.name.back() != '{',
                 bvh.source << ": joint name '" << j.name << "' cannot be written to a BVH file");
    indent(d);
    out += j.parent < 0 ? "ROOT " : "JOINT ";
    out += j.name;
    out += '\n';
    indent(d);
    out += "{\n";
    indent(d + 1);
    out += "OFFSET";
    vec(j.offset);
    indent(d + 1);
    out += "CHANNELS " + std::to_string(j.channels.size());
    for (BvhChannel c : j.channels) {
      out += ' ';
      out += channel_name(c);
    }
    out += '\n';
    open.push_back(static_cast<int>(i));
  }
  close_to(-1);
  out += "MOTION\nFrames: " + std::to_string(bvh.num_frames) + "\nFrame Time: ";
  append_number(out, bvh.frame_time);
  out += '\n';
  for (int f = 0; f < bvh.num_frames; ++f) {
    const auto v = bvh.frame(f);
    for (std::size_t c = 0; c < v.size(); ++c) {
      if (c) out += ' ';
      append_number(out, v[c]);
    }
    out += '\n';
  }
  return out;
}

void write_bvh(const std::filesystem::path& path, const Bvh& bvh) {
  write_file_atomic(path, format_bvh(bvh));
}

Mat3d bvh_rotation(std::span<const BvhChannel> channels, std::span<const double> degrees) {
  MOGRAS_CHECK(channels.size() == degrees.size(), "bvh_rotation: one angle per channel");
  Mat3d R = Mat3d::Identity();
  for (std::size_t i = 0; i < channels.size(); ++i) {
    MOGRAS_CHECK(is_rotation(channels[i]), "bvh_rotation: not a rotation channel");
    R = R * axis_rotation(channel_axis(channels[i]), degrees[i]);
  }
  return R;
}

std::array<double, 3> bvh_euler_degrees(const Mat3d& R, const std::array<BvhChannel, 3>& ch) {
  const int i = channel_axis(ch[0]), j = channel_axis(ch[1]), k = channel_axis(ch[2]);
  MOGRAS_CHECK(
      is_rotation(ch[0]) && is_rotation(ch[1]) && is_rotation(ch[2]) && i != j && j != k && i != k,
      "bvh_euler_degrees: needs three distinct rotation axes");
  // R = R_i(a) R_j(b) R_k(c); s = +1 for a cyclic order (XYZ, YZX, ZXY).
  const double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
  const double sb = std::clamp(s * R(i, k), -1.0, 1.0);
  double a = 0, b = std::asin(sb), c = 0;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-s * R(j, k), R(k, k));
    c = std::atan2(-s * R(i, j), R(i, i));
  } else {  // gimbal lock: only a +- c is defined; c = 0
    a = std::atan2(s * R(k, j), R(j, j));
  }
  const double deg = 180.0 / kPi;  // one factor, as above
  return {a * deg, b * deg, c * deg};
}

void bvh_forward_kinematics(const Bvh& bvh, std::span<const double> values, BvhPose& out) {
  MOGRAS_CHECK(values.size() == static_cast<std::size_t>(bvh.num_channels),
               bvh.source << ": forward kinematics needs " << bvh.num_channels
                          << " channel values, got " << values.size());
  const std::size_t n = bvh.joints.size();
  out.positions.resize(n);
  out.rotations.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const BvhJoint& j = bvh.joints[i];
    Vec3d t = j.offset;
    Mat3d R = Mat3d::Identity();
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      const double v = values[static_cast<std::size_t>(j.first_channel) + c];
      const BvhChannel ch = j.channels[c];
      if (is_rotation(ch))
        R = R * axis_rotation(channel_axis(ch), v);
      else
        t[channel_axis(ch)] += v;
    }
    if (j.parent < 0) {
      out.positions[i] = t;
      out.rotations[i] = R;
    } else {
      const auto p = static_cast<std::size_t>(j.parent);
      out.positions[i] = out.positions[p] + out.rotations[p] * t;
      out.rotations[i] = out.rotations[p] * R;
    }
  }
  out.end_sites.resize(bvh.end_sites.size());
  for (std::size_t e = 0; e < bvh.end_sites.size(); ++e) {
    const auto p = static_cast<std::size_t>(bvh.end_sites[e].parent);
    out.end_sites[e] = out.positions[p] + out.rotations[p] * bvh.end_sites[e].offset;
  }
}

BvhPose bvh_frame_pose(const Bvh& bvh, int f) {
  BvhPose pose;
  bvh_forward_kinematics(bvh, bvh.frame(f), pose);
  return pose;
}

BvhPose bvh_rest_pose(const Bvh& bvh) {
  const std::vector<double> zero(static_cast<std::size_t>(bvh.num_channels), 0.0);
  BvhPose pose;
  bvh_forward_kinematics(bvh, zero, pose);
  return pose;
}

}  // namespace mogras::io
