#include "render/mp4_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cmath>
#include <cstring>

#include "env/core/error.h"

namespace imapsim {

namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

// Frame rate as a rational: integer rates exactly, others to 1/1001 steps (29.97 -> 30000/1001).
AVRational fps_rational(double fps) {
  if (std::abs(fps - std::round(fps)) < 1e-9) return {static_cast<int>(std::lround(fps)), 1};
  return av_d2q(fps, 1000000);
}

// FFmpeg prints codec statistics to stderr by default; keep only real errors. The level is
// process-wide, which is what a command-line tool wants.
void quiet_ffmpeg_logs() {
  static const bool done = [] {
    av_log_set_level(AV_LOG_ERROR);
    return true;
  }();
  (void)done;
}

}  // namespace

struct Mp4Writer::Impl {
  std::string path;
  int width = 0, height = 0;
  AVFormatContext* format = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  std::int64_t next_pts = 0;
  bool header_written = false;
  bool closed = false;

  ~Impl() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&codec);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }

  // Sends `f` (nullptr flushes) and writes every packet the encoder hands back.
  void encode(AVFrame* f) {
    int rc = avcodec_send_frame(codec, f);
    if (rc < 0) IMAPSIM_FAIL(path, ": H.264 encoder rejected a frame: ", av_error(rc));
    while (true) {
      rc = avcodec_receive_packet(codec, packet);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) IMAPSIM_FAIL(path, ": H.264 encoding failed: ", av_error(rc));
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      rc = av_interleaved_write_frame(format, packet);
      if (rc < 0) IMAPSIM_FAIL(path, ": cannot write a video packet: ", av_error(rc));
    }
  }
};

Mp4Writer::Mp4Writer(const std::filesystem::path& path, int width, int height, VideoOptions o)
    : impl_(std::make_unique<Impl>()) {
  quiet_ffmpeg_logs();
  Impl& m = *impl_;
  m.path = path.string();
  m.width = width;
  m.height = height;
  if (width <= 0 || height <= 0 || width % 2 || height % 2)
    IMAPSIM_FAIL(m.path, ": video size ", width, "x", height, " must be positive and even (yuv420p)");
  if (!(o.fps > 0.0) || o.fps > 1000.0) IMAPSIM_FAIL(m.path, ": video fps ", o.fps, " outside (0, 1000]");
  if (o.crf < 0 || o.crf > 51) IMAPSIM_FAIL(m.path, ": video crf ", o.crf, " outside [0, 51]");
  if (o.threads < 0) IMAPSIM_FAIL(m.path, ": video threads ", o.threads, " is negative");

  int rc = avformat_alloc_output_context2(&m.format, nullptr, "mp4", m.path.c_str());
  if (rc < 0 || !m.format) IMAPSIM_FAIL(m.path, ": cannot create an MP4 muxer: ", av_error(rc));
  const AVCodec* encoder = avcodec_find_encoder_by_name("libx264");
  if (!encoder) encoder = avcodec_find_encoder(AV_CODEC_ID_H264);
  if (!encoder) IMAPSIM_FAIL(m.path, ": this FFmpeg has no H.264 encoder (install libavcodec with libx264)");
  m.stream = avformat_new_stream(m.format, nullptr);
  m.codec = avcodec_alloc_context3(encoder);
  if (!m.stream || !m.codec) IMAPSIM_FAIL(m.path, ": out of memory opening the encoder");

  const AVRational rate = fps_rational(o.fps);
  m.codec->width = width;
  m.codec->height = height;
  m.codec->pix_fmt = AV_PIX_FMT_YUV420P;
  m.codec->time_base = av_inv_q(rate);
  m.codec->framerate = rate;
  m.codec->gop_size = 10 * std::max(1, static_cast<int>(std::lround(o.fps)));
  m.codec->thread_count = o.threads;
  // Tag the matrix swscale converts with (BT.601, limited range) so that players do not guess
  // BT.709 for HD sizes and shift the colours.
  m.codec->colorspace = AVCOL_SPC_SMPTE170M;
  m.codec->color_range = AVCOL_RANGE_MPEG;
  if (m.format->oformat->flags & AVFMT_GLOBALHEADER) m.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "preset", o.preset.c_str(), 0);
  av_dict_set(&opts, "crf", std::to_string(o.crf).c_str(), 0);
  rc = avcodec_open2(m.codec, encoder, &opts);
  av_dict_free(&opts);
  if (rc < 0) IMAPSIM_FAIL(m.path, ": cannot open the H.264 encoder (preset '", o.preset, "'): ", av_error(rc));

  m.stream->time_base = m.codec->time_base;
  m.stream->avg_frame_rate = rate;
  rc = avcodec_parameters_from_context(m.stream->codecpar, m.codec);
  if (rc < 0) IMAPSIM_FAIL(m.path, ": cannot set stream parameters: ", av_error(rc));

  rc = avio_open(&m.format->pb, m.path.c_str(), AVIO_FLAG_WRITE);
  if (rc < 0) IMAPSIM_FAIL(m.path, ": cannot open for writing: ", av_error(rc));
  // faststart moves the index to the front so browsers can play while downloading.
  AVDictionary* mux = nullptr;
  av_dict_set(&mux, "movflags", "+faststart", 0);
  rc = avformat_write_header(m.format, &mux);
  av_dict_free(&mux);
  if (rc < 0) IMAPSIM_FAIL(m.path, ": cannot write the MP4 header: ", av_error(rc));
  m.header_written = true;

  m.frame = av_frame_alloc();
  m.packet = av_packet_alloc();
  if (!m.frame || !m.packet) IMAPSIM_FAIL(m.path, ": out of memory");
  m.frame->format = AV_PIX_FMT_YUV420P;
  m.frame->width = width;
  m.frame->height = height;
  rc = av_frame_get_buffer(m.frame, 0);
  if (rc < 0) IMAPSIM_FAIL(m.path, ": cannot allocate a video frame: ", av_error(rc));
  // The encoder may read the row padding past the picture width; zero it so that files do
  // not depend on what the allocator handed back.
  for (int plane = 0; plane < 3; ++plane)
    std::memset(m.frame->data[plane], 0, static_cast<std::size_t>(m.frame->linesize[plane]) * (plane ? height / 2 : height));
  // SWS_BILINEAR | SWS_ACCURATE_RND: exact, deterministic chroma subsampling.
  m.sws = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                         SWS_BILINEAR | SWS_ACCURATE_RND, nullptr, nullptr, nullptr);
  if (!m.sws) IMAPSIM_FAIL(m.path, ": cannot create the RGB to YUV converter");
}

Mp4Writer::~Mp4Writer() {
  try {
    close();
  } catch (const std::exception&) {
    // Destructors must not throw; callers who care call close().
  }
}

void Mp4Writer::write(const RgbImage& img) {
  Impl& m = *impl_;
  if (m.closed) IMAPSIM_FAIL(m.path, ": write after close");
  if (img.width != m.width || img.height != m.height ||
      img.rgb.size() != static_cast<std::size_t>(img.width) * img.height * 3)
    IMAPSIM_FAIL(m.path, ": frame ", m.next_pts, " is ", img.width, "x", img.height, ", the video is ",
                 m.width, "x", m.height);
  int rc = av_frame_make_writable(m.frame);
  if (rc < 0) IMAPSIM_FAIL(m.path, ": cannot reuse the video frame: ", av_error(rc));
  const std::uint8_t* src[1] = {img.rgb.data()};
  const int stride[1] = {3 * img.width};
  sws_scale(m.sws, src, stride, 0, img.height, m.frame->data, m.frame->linesize);
  m.frame->pts = m.next_pts++;
  m.encode(m.frame);
}

void Mp4Writer::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  if (!m.header_written) return;
  m.encode(nullptr);
  const int rc = av_write_trailer(m.format);
  if (rc < 0) IMAPSIM_FAIL(m.path, ": cannot write the MP4 trailer: ", av_error(rc));
  avio_closep(&m.format->pb);
}

int Mp4Writer::frames_written() const { return static_cast<int>(impl_->next_pts); }

VideoInfo probe_video(const std::filesystem::path& path, std::vector<RgbImage>* frames) {
  quiet_ffmpeg_logs();
  const std::string p = path.string();
  AVFormatContext* fmt = nullptr;
  int rc = avformat_open_input(&fmt, p.c_str(), nullptr, nullptr);
  if (rc < 0) IMAPSIM_FAIL(p, ": cannot open video: ", av_error(rc));
  struct Cleanup {
    AVFormatContext** fmt;
    AVCodecContext* dec = nullptr;
    AVFrame* frame = nullptr;
    AVPacket* packet = nullptr;
    SwsContext* sws = nullptr;
    ~Cleanup() {
      sws_freeContext(sws);
      av_packet_free(&packet);
      av_frame_free(&frame);
      avcodec_free_context(&dec);
      avformat_close_input(fmt);
    }
  } c{&fmt};
  rc = avformat_find_stream_info(fmt, nullptr);
  if (rc < 0) IMAPSIM_FAIL(p, ": cannot read stream info: ", av_error(rc));
  const AVCodec* decoder = nullptr;
  const int index = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
  if (index < 0 || !decoder) IMAPSIM_FAIL(p, ": has no decodable video stream");
  AVStream* st = fmt->streams[index];
  VideoInfo info;
  info.width = st->codecpar->width;
  info.height = st->codecpar->height;
  info.codec = avcodec_get_name(st->codecpar->codec_id);
  const char* pf = av_get_pix_fmt_name(static_cast<AVPixelFormat>(st->codecpar->format));
  info.pixel_format = pf ? pf : "unknown";
  info.fps = st->avg_frame_rate.den ? av_q2d(st->avg_frame_rate) : 0.0;
  info.duration_s = fmt->duration > 0 ? fmt->duration / static_cast<double>(AV_TIME_BASE) : 0.0;

  c.dec = avcodec_alloc_context3(decoder);
  c.frame = av_frame_alloc();
  c.packet = av_packet_alloc();
  if (!c.dec || !c.frame || !c.packet) IMAPSIM_FAIL(p, ": out of memory");
  avcodec_parameters_to_context(c.dec, st->codecpar);
  c.dec->thread_count = 1;
  rc = avcodec_open2(c.dec, decoder, nullptr);
  if (rc < 0) IMAPSIM_FAIL(p, ": cannot open the ", info.codec, " decoder: ", av_error(rc));

  auto drain = [&]() {
    while (avcodec_receive_frame(c.dec, c.frame) == 0) {
      ++info.frame_count;
      if (frames) {
        RgbImage img;
        img.width = c.frame->width;
        img.height = c.frame->height;
        img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
        c.sws = sws_getCachedContext(c.sws, img.width, img.height, static_cast<AVPixelFormat>(c.frame->format),
                                     img.width, img.height, AV_PIX_FMT_RGB24, SWS_BILINEAR | SWS_ACCURATE_RND,
                                     nullptr, nullptr, nullptr);
        std::uint8_t* dst[1] = {img.rgb.data()};
        const int stride[1] = {3 * img.width};
        sws_scale(c.sws, c.frame->data, c.frame->linesize, 0, img.height, dst, stride);
        frames->push_back(std::move(img));
      }
      av_frame_unref(c.frame);
    }
  };
  while (av_read_frame(fmt, c.packet) >= 0) {
    if (c.packet->stream_index == index) {
      rc = avcodec_send_packet(c.dec, c.packet);
      if (rc < 0 && rc != AVERROR(EAGAIN)) IMAPSIM_FAIL(p, ": corrupt video packet: ", av_error(rc));
      drain();
    }
    av_packet_unref(c.packet);
  }
  avcodec_send_packet(c.dec, nullptr);
  drain();
  return info;
}

}  // namespace imapsim
