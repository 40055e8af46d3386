// uvdose dashboard: loads the state once from the JSON API, then follows /api/v1/events. Its only
// library is three.js from Debian's libjs-three, served by the daemon (the 3D body); nothing is
// fetched from elsewhere, and without three.js the page keeps its PNG maps.
'use strict';

// A token given once in the page's address (/?token=...) moves to a same-site cookie, which every
// read of the page (fetch, images, the event stream) carries; the API refuses tokens in URLs.
const urlToken = new URLSearchParams(location.search).get('token');
if (urlToken) {
  document.cookie = 'uvdose_token=' + encodeURIComponent(urlToken) + '; path=/; SameSite=Strict';
  history.replaceState(null, '', location.pathname);
}
const $ = (id) => document.getElementById(id);
const fmt = (v, digits = 3) => (v === null || v === undefined) ? '–' : Number(v).toFixed(digits);
// A dose rounded for reading that is not zero never reads 0 (a trace is "<1"), as the server's
// dose::rounded_not_zero (engine/dose/dose_text.cpp).
function roundedNotZero(value, decimals) {
  const step = 10 ** -decimals;
  return value > 0 && value < step / 2 ? '<' + step.toFixed(decimals) : Number(value).toFixed(decimals);
}
const curve = [];  // the station's today: {t, g, d, b} in W/m2
let curveDay = null;  // the station's local day (YYYY-MM-DD) of the curve
let stationZone;   // IANA zone of the station: times and "today" are the station's
let clockNote = '';  // "virtual clock, 600× real time" when the daemon runs on one
let lastMinute = null;
let lastProfiles = [];
let flagLegend = [];

// Times as the station's clock shows them, whatever the browser's own zone is.
// One formatter per kind of text and zone: building one per call cost a millisecond each, and the
// chart asks once per point of the day.
const formatters = new Map();
function zoned(options, zone = stationZone) {
  const key = JSON.stringify(options) + '|' + zone;
  let f = formatters.get(key);
  if (!f) {
    try { f = new Intl.DateTimeFormat('en-GB', {...options, timeZone: zone}); } catch (e) {
      f = new Intl.DateTimeFormat('en-GB', options);
    }
    formatters.set(key, f);
  }
  return f;
}
function localTime(date, withSeconds = false) {
  const o = {hour: '2-digit', minute: '2-digit', hourCycle: 'h23'};
  if (withSeconds) o.second = '2-digit';
  return zoned(o).format(date);
}
// "Fri 21 Jun 10:32": an alert or a poll may be from another day than today.
const localDateTime = (date) => zoned({weekday: 'short', day: 'numeric', month: 'short', hour: '2-digit',
  minute: '2-digit', hourCycle: 'h23'}).format(date).replace(',', '');
// The station's local day (YYYY-MM-DD) of an instant: "today" turns at the station's midnight.
function stationDay(date) {
  const parts = zoned({year: 'numeric', month: '2-digit', day: '2-digit'}).formatToParts(date);
  const get = (type) => parts.find((p) => p.type === type).value;
  return `${get('year')}-${get('month')}-${get('day')}`;
}
// Hour (0..24, fractional) of an instant in the station's zone, for the chart's axis.
function localHour(t) {
  const parts = zoned({hour: 'numeric', minute: 'numeric', hourCycle: 'h23'}).formatToParts(new Date(t * 1000));
  const get = (type) => Number(parts.find((p) => p.type === type).value);
  return get('hour') + get('minute') / 60;
}

// WHO categories are defined on the UV index rounded to a whole number (Global Solar UV Index,
// 2002): 10.46 is reported as 10 (Very high), 10.5 as 11 (Extreme). The page shows that number
// and the category of that number, with the exact value beside it.
const WHO_BANDS = [
  {max: 2, name: 'Low', colour: '#289500', text: '#fff', advice: 'No protection needed.'},
  {max: 5, name: 'Moderate', colour: '#f7e400', text: '#1b1f24', advice: 'Protection needed: shade at midday, shirt, sunscreen, hat.'},
  {max: 7, name: 'High', colour: '#f85900', text: '#fff', advice: 'Protection needed: shade at midday, shirt, sunscreen, hat.'},
  {max: 10, name: 'Very high', colour: '#d8001d', text: '#fff', advice: 'Extra protection: avoid being outside at midday.'},
  {max: Infinity, name: 'Extreme', colour: '#6b49c8', text: '#fff', advice: 'Extra protection: avoid being outside at midday.'},
];
function whoUvi(uvi) {
  const index = Math.max(0, Math.round(uvi));
  return {index, band: WHO_BANDS.find((b) => index <= b.max)};
}

// Quality flags in words: the names the API gives (flag_names), the legend from /api/v1/quality-flags.
function showLegend() {
  const dl = $('flag-legend');
  dl.replaceChildren(...flagLegend.flatMap((f) => {
    const dt = document.createElement('dt');
    dt.textContent = f.name;
    dt.title = f.hex;
    const dd = document.createElement('dd');
    dd.textContent = f.meaning;
    return [dt, dd];
  }));
}

function showMinute(m) {
  if (!m) return;
  lastMinute = m;
  const uvi = m.uvi;
  const box = $('uvi-box');
  const pointer = $('uvi-pointer');
  if (uvi === null) {
    $('uvi-value').textContent = '–';
    $('uvi-exact').textContent = '';
    $('uvi-band').textContent = m.status;
    box.style.background = '#888';
    box.style.color = '#fff';
    box.setAttribute('aria-label', 'UV index unknown this minute (' + m.status + ')');
    pointer.hidden = true;
    $('uvi-advice').textContent = '';
  } else {
    const {index, band} = whoUvi(uvi);
    $('uvi-value').textContent = String(index);
    $('uvi-exact').textContent = `(${uvi.toFixed(2)})`;
    $('uvi-band').textContent = band.name;
    box.style.background = band.colour;
    box.style.color = band.text;
    box.setAttribute('aria-label', `UV index ${index} (${uvi.toFixed(2)}), ${band.name}`);
    // The scale's five bands have equal widths; the pointer sits inside the band of the rounded UVI.
    const i = WHO_BANDS.indexOf(band);
    const lo = i ? WHO_BANDS[i - 1].max + 0.5 : 0, hi = Number.isFinite(band.max) ? band.max + 0.5 : 14;
    const within = Math.min(1, Math.max(0, (uvi - lo) / (hi - lo)));
    pointer.hidden = false;
    pointer.style.left = (100 * (i + within) / WHO_BANDS.length) + '%';
    $('uvi-scale').setAttribute('aria-valuenow', uvi.toFixed(2));
    $('uvi-scale').setAttribute('aria-valuetext', `${index}, ${band.name}`);
    $('uvi-advice').textContent = band.advice;
  }
  const when = new Date(m.time);
  $('minute-time').textContent = 'at ' + localTime(when);
  $('minute-time').setAttribute('title', m.time);
  // The header's clock is the station's: the minute just processed (virtual in a demo).
  $('station-clock').textContent = `${localDateTime(when)} station time${clockNote ? ' · ' + clockNote : ''}`;
  $('sun-elevation').textContent = fmt(m.sun.elevation_deg, 1) + '°' + (m.sun.elevation_deg < 0 ? ' (night)' : '');
  $('sun-azimuth').textContent = fmt(m.sun.azimuth_deg, 0) + '°';
  // A radiometer in the dark reads slightly below zero (its dark offset); the doses count such a
  // minute as 0 ("clipped"), and so does the page, saying what the sensor read.
  const irradiance = (v) => (v !== null && v !== undefined && v < 0
    ? `0 W/m² (reads ${Number(v).toFixed(4)}: dark offset)` : fmt(v, 4) + ' W/m²');
  $('global').textContent = irradiance(m.components.global_wm2);
  $('diffuse').textContent = irradiance(m.components.diffuse_wm2);
  $('direct').textContent = irradiance(m.components.direct_normal_wm2);
  const names = m.flag_names || [];
  $('quality').textContent = m.status + (names.length ? ' · ' + names.join(', ') : '');
  $('quality').title = m.flags ? 'quality flags 0x' + m.flags.toString(16) + ' (legend under Instruments)' : 'no quality flags';
  addToCurve(m);
}

function addToCurve(m) {
  const day = stationDay(new Date(m.time));
  if (curveDay && day !== curveDay) curve.length = 0;
  curveDay = day;
  $('chart-day').textContent = day;
  if (curve.length && curve[curve.length - 1].t >= m.minute_utc_s) return;
  const mu = Math.max(0, Math.cos(m.sun.zenith_deg * Math.PI / 180));
  curve.push({t: m.minute_utc_s, g: m.components.global_wm2, d: m.components.diffuse_wm2,
              b: m.components.direct_normal_wm2 * mu});
  scheduleDraw();
}

// Many minutes can arrive at once (virtual time, a resumed stream): draw once per frame at most.
let drawPending = false;
function scheduleDraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => { drawPending = false; drawCurve(); });
}

function drawCurve() {
  const c = $('uv-chart');
  // Draw at the device's pixel density and the width the layout gives the canvas.
  const ratio = window.devicePixelRatio || 1;
  const cssW = Math.max(280, c.clientWidth || 800), cssH = cssW < 500 ? 200 : 280;
  if (c.width !== Math.round(cssW * ratio) || c.height !== Math.round(cssH * ratio)) {
    c.width = Math.round(cssW * ratio);
    c.height = Math.round(cssH * ratio);
    c.style.height = cssH + 'px';
  }
  const ctx = c.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  const w = cssW, h = cssH, left = 34, right = 14, top = 24, bottom = 26;
  ctx.clearRect(0, 0, w, h);
  c.dataset.points = String(curve.length);
  if (!curve.length) return;
  // A whole daylight day on the x axis (05:00..22:00 local, wider if data fall outside), so that
  // the curve grows from left to right through the day instead of rescaling every minute.
  const hours = curve.map((p) => localHour(p.t));
  const h0 = Math.min(5, Math.floor(Math.min(...hours))), h1 = Math.max(22, Math.ceil(Math.max(...hours)));
  const uviMax = Math.max(4, Math.ceil(Math.max(...curve.map((p) => p.g)) * 40 * 1.1));
  const x = (hour) => left + (w - left - right) * (hour - h0) / (h1 - h0);
  const y = (wm2) => h - bottom - (h - top - bottom) * Math.min(1.05, wm2 * 40 / uviMax);
  // WHO bands as a faint background, so the curve reads against the scale shown above.
  for (let i = 0, lo = 0; i < WHO_BANDS.length && lo < uviMax; lo = WHO_BANDS[i].max + 0.5, i++) {
    const hi = Math.min(uviMax, WHO_BANDS[i].max + 0.5);
    ctx.fillStyle = WHO_BANDS[i].colour + '22';
    ctx.fillRect(left, y(hi / 40), w - left - right, y(lo / 40) - y(hi / 40));
  }
  ctx.font = '12px system-ui, sans-serif';
  ctx.strokeStyle = '#d0d4da';
  ctx.fillStyle = '#4a525c';
  ctx.lineWidth = 1;
  const step = uviMax <= 6 ? 1 : 2;
  for (let u = 0; u <= uviMax; u += step) {
    ctx.beginPath(); ctx.moveTo(left, y(u / 40)); ctx.lineTo(w - right, y(u / 40)); ctx.stroke();
    ctx.fillText(String(u), 6, y(u / 40) + 4);
  }
  // Hour labels centred on their tick, but kept inside the canvas: the last one ("22:00") was cut.
  const hourStep = w < 500 ? 4 : 2;
  for (let hr = Math.ceil(h0 / hourStep) * hourStep; hr <= h1; hr += hourStep) {
    ctx.beginPath(); ctx.moveTo(x(hr), h - bottom); ctx.lineTo(x(hr), h - bottom + 4); ctx.stroke();
    const label = String(hr).padStart(2, '0') + ':00';
    const width = ctx.measureText(label).width;
    ctx.fillText(label, Math.min(w - width - 1, Math.max(1, x(hr) - width / 2)), h - 8);
  }
  ctx.fillText('UV index', 6, 12);
  for (const [key, colour] of [['d', '#1f9e89'], ['b', '#f07f13'], ['g', '#6b49c8']]) {
    ctx.strokeStyle = colour;
    ctx.lineWidth = key === 'g' ? 2.5 : 1.8;
    ctx.beginPath();
    curve.forEach((p, i) => (i ? ctx.lineTo(x(hours[i]), y(p[key])) : ctx.moveTo(x(hours[i]), y(p[key]))));
    ctx.stroke();
  }
  const last = curve[curve.length - 1];
  ctx.fillStyle = '#6b49c8';
  ctx.beginPath(); ctx.arc(x(hours[hours.length - 1]), y(last.g), 3.5, 0, 2 * Math.PI); ctx.fill();
  const peak = curve.reduce((a, p) => (p.g > a.g ? p : a), curve[0]);
  $('chart-summary').textContent = `${curve.length} minutes today; highest UV index ${(peak.g * 40).toFixed(1)} ` +
      `at ${localTime(new Date(peak.t * 1000))}; now ${(last.g * 40).toFixed(1)}.`;
  // The day so far in two numbers: its peak, and the dose a horizontal surface received (each
  // minute's global irradiance times 60 s; 1 SED = 100 J/m²).
  $('uvi-peak').textContent = `${(peak.g * 40).toFixed(1)} at ${localTime(new Date(peak.t * 1000))}`;
  const horizontal_jm2 = curve.reduce((sum, p) => sum + p.g * 60, 0);
  $('horizontal-dose').textContent = `${(horizontal_jm2 / 100).toFixed(1)} SED (${horizontal_jm2.toFixed(0)} J/m²)`;
}

// Dose as text: tenths below 100 J/m², so that a morning's slow growth is visible.
const dose = (jm2) => (jm2 < 100 ? jm2.toFixed(1) : jm2.toFixed(0)) + ' J/m²';
// A zone's name as people say it, the side first ("forearm_outer_left" -> "left forearm outer"):
// cut to the width of a bar's label, the side was the part lost, and left and right read alike.
const zoneName = (z) => {
  const side = /_(left|right)$/.exec(z);
  const rest = (side ? z.slice(0, -side[0].length) : z).replace(/_/g, ' ');
  return side ? `${side[1]} ${rest}` : rest;
};
const sharedScale = () => $('shared-scale').checked;
let sharedScaleMax = 1;
const scaleOf = (p) => (sharedScale() ? sharedScaleMax : p.map_scale_max_jm2) || 1;

// viridis at nine stops (entries 0, 32, ..., 255 of the table the daemon's renderer uses), so the
// page's colour bars and 3D colours match the PNG maps.
const VIRIDIS = ['#440154', '#472d7b', '#3b528b', '#2c728e', '#21918c', '#28ae80', '#5ec962', '#addc30', '#fde725'];
const VIRIDIS_RGB = VIRIDIS.map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16) / 255));
function viridis(t) {
  const u = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0)) * (VIRIDIS_RGB.length - 1);
  const i = Math.min(VIRIDIS_RGB.length - 2, Math.floor(u)), f = u - i;
  return VIRIDIS_RGB[i].map((c, k) => c + f * (VIRIDIS_RGB[i + 1][k] - c));
}
// The seed paper's false colour, as the engine's render module has it: the dose scaled to levels
// 0..255 of the scale, blue below 100, green 100..200, red above.
function paperColour(t) {
  const level = Math.min(255, Math.max(0, Math.round(255 * (Number.isFinite(t) ? t : 0))));
  return level < 100 ? [0, 0, 1] : level <= 200 ? [0, 1, 0] : [1, 0, 0];
}
const PAPER_GRADIENT = 'linear-gradient(to top, #00f 0 39.2%, #0f0 39.2% 78.6%, #f00 78.6% 100%)';
// A colour bar drawn by the page (readable at any size): gradient, 0, half and the top in J/m².
// With `log`, the middle tick is the scale's geometric middle; with `clipped` (a share of the
// vertices above the top, drawn in the top colour), the top says so.
function drawScale(el, max, colours = 'viridis', {log = false, clipped = 0} = {}) {
  el.innerHTML = '<span class="ramp"></span><span class="ticks"><span></span><span></span><span></span></span>';
  el.querySelector('.ramp').style.background =
      colours === 'paper' ? PAPER_GRADIENT : `linear-gradient(to top, ${VIRIDIS.join(', ')})`;
  el.dataset.colours = colours;
  const ticks = el.querySelectorAll('.ticks span');
  const over = clipped > 0 ? `≥ ${dose(max)} (${(100 * clipped).toFixed(clipped < 0.01 ? 1 : 0)} % above)` : dose(max);
  ticks[0].textContent = over;
  ticks[1].textContent = dose(log ? logMiddle(max) : max / 2);
  ticks[2].textContent = '0 J/m²';
  el.dataset.max = String(max);
  el.dataset.clipped = String(clipped);
  el.dataset.log = log ? '1' : '0';
  el.setAttribute('title', `colour scale 0 to ${dose(max)}${log ? ', logarithmic over three decades' : ''}` +
                  (clipped > 0 ? `; ${(100 * clipped).toFixed(1)} % of the vertices are above it` : ''));
}
// The log scale spans three decades below its top: t = log10(1 + 999 v / top) / 3.
const logT = (v, max) => Math.log10(1 + 999 * Math.max(0, v) / max) / 3;
const logMiddle = (max) => max * (10 ** 1.5 - 1) / 999;
// The dose below which a share `q` of the values lie (the colour scale's robust top).
function quantile(values, q) {
  const sorted = Float64Array.from(values).filter(Number.isFinite).sort();
  return sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))] : 0;
}

function profileCard(p) {
  let card = document.getElementById('profile-' + p.name);
  if (!card) {
    card = document.createElement('section');
    card.className = 'card profile';
    card.id = 'profile-' + p.name;
    card.setAttribute('aria-labelledby', 'profile-title-' + p.name);
    card.innerHTML = `<h2 id="profile-title-${p.name}"></h2><p class="meta"></p><p class="state"></p>
      <div class="body">
        <figure class="maps">
          <a class="map-link" data-view="front"><img alt="" data-view="front" width="240" height="480"></a>
          <a class="map-link" data-view="back"><img alt="" data-view="back" width="240" height="480"></a>
          <div class="colour-bar" aria-hidden="true"></div>
          <figcaption></figcaption>
        </figure>
        <div class="zone-lists">
          <ul class="zones top"></ul>
          <details class="more"><summary></summary><ul class="zones rest"></ul></details>
        </div>
      </div>`;
    card.querySelector('.zones.top').setAttribute('aria-label', 'Most exposed zones, ' + p.name);
    card.querySelector('.zones.rest').setAttribute('aria-label', 'Other zones, ' + p.name);
    $('profiles').appendChild(card);
  }
  // The views that show the body's posture (the API's map_views): a lying body from above and its
  // side, a bent one from its side and above, an upright one from the front and back.
  const views = p.map_views || ['front', 'back'];
  card.querySelectorAll('.maps img').forEach((img, i) => {
    img.dataset.view = img.parentElement.dataset.view = views[i];
    img.alt = `False-colour map of today's dose on the ${p.name} body, ${views[i]} view`;
  });
  card.querySelector('.maps figcaption').textContent = `${views.join(' · ')} (select a picture to download it)`;
  card.querySelector('h2').textContent = p.name.replace(/_/g, ' ');
  card.querySelector('.meta').textContent = `${p.description || ''} Skin type ${p.skin_type} (MED ${p.med_jm2} J/m²).`;
  card.querySelector('.state').textContent = (p.outdoors ? 'Outdoors now: ' + p.period : 'Indoors now') +
      ` · day ${p.local_day} (${p.timezone})`;
  card.classList.toggle('indoors', !p.outdoors);
  return card;
}

// A new picture is fetched and decoded off-screen and swapped in only when ready, so the shown
// map never blanks while the next minute's loads. One fetch per picture at a time: when minutes
// come faster than pictures load (virtual time, a slow phone link), only the newest is fetched next.
function loadMap(img, url) {
  img.dataset.wanted = url;
  if (img.dataset.loading || img.getAttribute('src') === url) return;
  img.dataset.loading = '1';
  const next = new Image();
  const settle = (ok) => {
    img.dataset.loading = '';
    // Counts of pictures shown and failed, for tests and for a look in the inspector.
    const key = ok ? 'loads' : 'errors';
    img.dataset[key] = String(Number(img.dataset[key] || 0) + 1);
    if (img.dataset.wanted !== url) loadMap(img, img.dataset.wanted);
  };
  next.src = url;
  next.decode().then(() => { img.src = url; img.parentElement.href = url; settle(true); }, () => settle(false));
}

function showProfiles(profiles, minute, shared) {
  lastProfiles = profiles;
  if (shared !== undefined) sharedScaleMax = shared;
  else sharedScaleMax = Math.max(1, ...profiles.map((p) => p.map_scale_max_jm2 || 0));
  for (const p of profiles) {
    const card = profileCard(p);
    const scale = sharedScale() ? 'shared' : 'profile';
    for (const img of card.querySelectorAll('.maps img')) {
      loadMap(img, (`/api/v1/profiles/${encodeURIComponent(p.name)}/map.png?view=${img.dataset.view}` +
                    `&scale=${scale}&m=${minute ? minute.minute_utc_s : 0}`));
      img.parentElement.download = `uvdose-${p.name}-${p.local_day}-${img.dataset.view}.png`;
    }
    drawScale(card.querySelector('.maps .colour-bar'), scaleOf(p));
    const rows = [];
    const zones = [...p.zones].sort((a, b) => b.total_jm2 - a.total_jm2);
    const thresholdOf = (z) => (z.thresholds.length ? Math.min(...z.thresholds.map((t) => t.threshold_jm2)) : p.med_jm2);
    // One scale for every bar of the profile: 626 and 313 J/m² look twice as long as each other,
    // whatever their thresholds (each zone's own scale once gave every zone past it the same bar).
    const barScale = Math.max(1, ...zones.map((z) => Math.max(thresholdOf(z), z.total_jm2))) * 1.05;
    for (const z of zones) {
      const threshold = thresholdOf(z);
      const li = document.createElement('li');
      li.dataset.zone = z.zone;
      li.dataset.totalJm2 = String(z.total_jm2);
      li.innerHTML = `<span class="name"></span><span class="bar" role="meter" aria-valuemin="0"><span class="fill"></span><span class="band"></span><span class="mark"></span></span><span class="value"></span><span class="er"></span><span class="ttt"></span>`;
      li.querySelector('.name').textContent = zoneName(z.zone);
      li.querySelector('.name').title = zoneName(z.zone);
      const bar = li.querySelector('.bar');
      const percent = 100 * z.total_jm2 / threshold;
      bar.setAttribute('aria-valuemax', barScale.toFixed(0));
      bar.setAttribute('aria-valuenow', z.total_jm2.toFixed(1));
      bar.setAttribute('aria-label', `${zoneName(z.zone)}: ${dose(z.total_jm2)}, ${roundedNotZero(percent, 0)} % of its ` +
                       `threshold of ${threshold.toFixed(0)} J/m², ${roundedNotZero(z.percent_med, 0)} % of a MED, ` +
                       `exposure ratio ${exposureRatio(z.exposure_ratio)}, ± ${dose(z.U95_jm2 || 0)} (U95)`);
      const fill = li.querySelector('.fill');
      fill.style.width = (100 * z.total_jm2 / barScale) + '%';
      fill.classList.toggle('over', z.total_jm2 >= threshold);
      fill.classList.toggle('near', z.total_jm2 < threshold && z.total_jm2 >= 0.75 * threshold);
      li.querySelector('.mark').style.left = (100 * threshold / barScale) + '%';
      // The U95 band (k = 2) around the dose: where a threshold inside it may or may not be reached.
      const band = li.querySelector('.band'), u95 = z.U95_jm2 || 0;
      band.style.left = (100 * Math.max(0, z.total_jm2 - u95) / barScale) + '%';
      band.style.width = (100 * (Math.min(barScale, z.total_jm2 + u95) - Math.max(0, z.total_jm2 - u95)) / barScale) + '%';
      band.title = `${dose(z.total_jm2)} ± ${dose(u95)} (U95, k = 2)`;
      li.dataset.u95Jm2 = String(u95);
      li.querySelector('.value').textContent = dose(z.total_jm2);
      // The exposure ratio beside the dose: the zone's share of the ambient outdoor dose.
      const er = li.querySelector('.er');
      er.textContent = 'ER ' + exposureRatio(z.exposure_ratio);
      er.title = `exposure ratio: this zone's dose over the horizontal dose while ${p.name} was outdoors ` +
                 `(${dose(p.ambient_outdoor_jm2 || 0)} today)`;
      const ttt = li.querySelector('.ttt');
      const next = z.thresholds.filter((t) => !t.reached && t.minutes_to_threshold !== null)
          .sort((a, b) => a.minutes_to_threshold - b.minutes_to_threshold)[0];
      const reached = z.thresholds.filter((t) => t.reached).map((t) => t.rule);
      // A time to threshold beyond the rest of a day says nothing useful: the rate changes hourly.
      if (reached.length) ttt.textContent = 'reached: ' + reached.join(', ');
      else if (next && next.minutes_to_threshold <= 12 * 60)
        ttt.textContent = `${next.rule} in ${duration(next.minutes_to_threshold)} at this rate`;
      li.classList.toggle('has-ttt', Boolean(ttt.textContent));
      rows.push(li);
    }
    // The most exposed zones first and always visible; the others one click away, so that an
    // indoor profile's column of zeros does not fill a phone screen.
    card.querySelector('.zones.top').replaceChildren(...rows.slice(0, TOP_ZONES));
    card.querySelector('.zones.rest').replaceChildren(...rows.slice(TOP_ZONES));
    const more = card.querySelector('.more');
    more.hidden = rows.length <= TOP_ZONES;
    more.querySelector('summary').textContent = `${rows.length - TOP_ZONES} more zones`;
  }
  viewer.profilesChanged(profiles, minute);
}
const TOP_ZONES = 8;

// An exposure ratio as the API gives it: null (no outdoor ambient yet) shows as a dash.
function exposureRatio(ratio) {
  return ratio === null || ratio === undefined ? '–' : ratio.toFixed(2);
}

function duration(minutes) {
  const m = Math.round(minutes);
  if (m < 1) return 'under a minute';
  return m < 60 ? `${m} min` : `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
}

// ---- Alerts: one line per rule, profile and day; acknowledged after signing in. -----------------
// The token for writes is kept in this tab (sessionStorage) and sent as a header; the API refuses
// it in URLs and never takes the read cookie for writes.
const writeToken = () => sessionStorage.getItem('uvdose_write_token');
function showSignIn() {
  const signedIn = Boolean(writeToken());
  $('signin-summary').textContent = signedIn ? 'Signed in: alerts can be acknowledged' : 'Sign in to acknowledge';
  $('signout').hidden = !signedIn;
  $('token-input').hidden = signedIn;
  $('token-input').required = !signedIn;
  $('signin-form').querySelector('button[type=submit]').hidden = signedIn;
  document.body.classList.toggle('signed-in', signedIn);
}
// The token is tried before the page says "signed in": an empty acknowledgement is refused with 400
// (a bad body) only once the token passed, with 401 for a wrong token and 403 when the server has
// none configured, and it changes nothing.
async function tryToken(token) {
  const r = await fetch('/api/v1/alerts/acknowledge', {method: 'POST',
    headers: {'Content-Type': 'application/json', 'Authorization': 'Bearer ' + token}, body: '{"ids": []}'});
  if (r.status === 400) return null;
  const p = await r.json().catch(() => ({}));
  return p.detail || 'HTTP ' + r.status;
}
$('signin-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  const token = $('token-input').value.trim();
  $('signin-state').textContent = 'Checking the token…';
  let refused;
  try { refused = await tryToken(token); } catch (e) { refused = String(e); }
  if (refused) {
    $('signin-state').textContent = 'Not signed in: ' + refused;
    return;
  }
  sessionStorage.setItem('uvdose_write_token', token);
  $('token-input').value = '';
  $('signin-state').textContent = 'Signed in for this tab.';
  showSignIn();
  refreshAlerts();
});
$('alerts-scope').addEventListener('change', () => refreshAlerts());
$('signout').addEventListener('click', () => {
  sessionStorage.removeItem('uvdose_write_token');
  $('signin-state').textContent = 'Signed out.';
  showSignIn();
  refreshAlerts();
});

async function acknowledge(ids, button) {
  button.disabled = true;
  try {
    const r = await fetch('/api/v1/alerts/acknowledge', {method: 'POST',
      headers: {'Content-Type': 'application/json', 'Authorization': 'Bearer ' + writeToken()},
      body: JSON.stringify({ids})});
    if (r.status === 401 || r.status === 403) {
      const p = await r.json();
      $('signin-state').textContent = 'Not acknowledged: ' + p.detail;
      $('signin').open = true;
      button.disabled = false;
      return;
    }
    if (!r.ok) throw new Error('HTTP ' + r.status);
  } catch (e) {
    $('signin-state').textContent = 'Not acknowledged: ' + e;
    button.disabled = false;
  }
  refreshAlerts();  // the event stream tells every other page
}

// The highest UV index of the station's day so far, from today's curve (global x 40 m2/W).
const curvePeakUvi = () => (curve.length ? 40 * Math.max(...curve.map((p) => p.g)) : null);
function groupText(g) {
  if (g.kind === 'uvi') {
    // The alert's value is the minute's that fired it; on the day it fired, the day's peak since
    // (a rule fires once a day) is what the line has to say.
    const peak = g.local_day === curveDay ? curvePeakUvi() : null;
    return `UV index reached ${g.threshold} (${Number(g.max_value).toFixed(1)} then` +
        (peak !== null && peak > g.max_value ? `; today's peak so far ${peak.toFixed(1)})` : ')');
  }
  if (g.kind === 'storage') return 'Minutes outside the database';
  const zones = g.zones.map(zoneName);
  const shown = zones.slice(0, 4).join(', ') + (zones.length > 4 ? `, and ${zones.length - 4} more` : '');
  return `${g.profile.replace(/_/g, ' ')}: ${g.count} zone${g.count > 1 ? 's' : ''} past ${dose(g.threshold)} (${shown})`;
}

const ALERT_LINES = 6;
let alertsInFlight = null, alertsAgain = false;
function refreshAlerts() {
  // Alerts come in bursts (one per zone); one request answers all of a burst, and one more after.
  if (alertsInFlight) { alertsAgain = true; return alertsInFlight; }
  alertsInFlight = (async () => {
    try {
      // Active: today's and those kept until acknowledged. Recent: every alert of the last week,
      // acknowledged or not, so that yesterday's do not vanish at midnight.
      const recent = $('alerts-scope').value === 'recent';
      const r = await fetch(recent ? '/api/v1/alerts?limit=1000' : '/api/v1/alerts?active=1&limit=1000');
      const answer = await r.json();
      const weekAgo = lastMinute ? Date.parse(lastMinute.time) - 7 * 86400e3 : -Infinity;
      const groups = recent ? answer.groups.filter((g) => Date.parse(g.last_time) >= weekAgo) : answer.groups;
      const alerts = answer.alerts, total = groups.reduce((n, g) => n + g.count, 0);
      const storage = alerts.filter((a) => a.kind === 'storage');
      const items = groups.map((g) => {
        const li = document.createElement('li');
        li.className = 'alert-item kind-' + g.kind;
        li.dataset.rule = g.rule;
        li.dataset.count = String(g.count);
        li.dataset.ids = g.ids.join(',');
        const time = document.createElement('time');
        time.dateTime = g.last_time;
        const first = new Date(g.first_time), last = new Date(g.last_time);
        time.textContent = localDateTime(first) + (g.count > 1 && g.last_time !== g.first_time ? '–' + localTime(last) : '');
        const rule = document.createElement('b');
        rule.textContent = g.rule;
        const text = document.createElement('span');
        text.textContent = g.kind === 'storage' ? ((storage[0] || {}).message || groupText(g)) : groupText(g);
        li.append(time, ' ', rule, ' ', text);
        if (g.kind !== 'storage' && !recent) {
          const button = document.createElement('button');
          button.type = 'button';
          button.className = 'ack';
          button.textContent = 'Acknowledge';
          button.setAttribute('aria-label', `Acknowledge ${g.rule}, ${g.count} alert(s)`);
          button.addEventListener('click', () => acknowledge(g.ids, button));
          li.append(' ', button);
        }
        return li;
      });
      if (!items.length) {
        const li = document.createElement('li');
        li.className = 'none';
        li.textContent = 'none';
        items.push(li);
      }
      // The first lines shown, the rest one click away: a list cut by its box's edge hid half a line.
      const shown = items.slice(0, ALERT_LINES), rest = items.slice(ALERT_LINES);
      if (rest.length) {
        const li = document.createElement('li');
        li.className = 'more-alerts';
        li.innerHTML = '<details><summary></summary><ul></ul></details>';
        li.querySelector('summary').textContent = `${rest.length} more line${rest.length > 1 ? 's' : ''}`;
        li.querySelector('ul').replaceChildren(...rest);
        shown.push(li);
      }
      $('alerts').replaceChildren(...shown);
      // The badge counts the lines the list shows (one per rule, profile and day), its title the alerts.
      const lines = groups.length;
      $('alert-count').textContent = String(lines);
      $('alert-count').title = `${lines} line${lines === 1 ? '' : 's'}, ${total} alert${total === 1 ? '' : 's'}` +
          (recent ? ' in the last 7 days' : ' active');
      $('alert-count').dataset.alerts = String(total);
      $('alert-count').classList.toggle('some', lines > 0 && !recent);
    } catch (e) {
      /* the connection line says when the daemon is away */
    } finally {
      alertsInFlight = null;
      if (alertsAgain) { alertsAgain = false; refreshAlerts(); }
    }
  })();
  return alertsInFlight;
}

// ---- Instrument health: per instrument and channel, from /api/v1/status. -------------------------
const ERROR_WORDS = {timeout: 'timeouts', crc_error: 'checksum errors', parse_error: 'malformed answers',
  modbus_exception: 'Modbus exceptions', out_of_range: 'out of range', saturated: 'saturated',
  stale: 'stale values', disconnected: 'disconnected', device_fault: 'device faults', wrong_device: 'wrong device'};
const errorsText = (errors) => {
  const parts = Object.entries(errors || {}).map(([k, n]) => `${n} ${ERROR_WORDS[k] || k}`);
  return parts.length ? parts.join(', ') : 'none';
};
const UNIT_WORDS = {wm2: 'W/m²', mwm2: 'mW/m²', med_per_hour: 'MED/h', uvi: 'UVI', volt: 'V'};
function showHealth(status) {
  const box = $('instruments');
  if (!status.instruments.length) { box.innerHTML = '<p class="muted">No instrument configured.</p>'; return; }
  box.replaceChildren(...status.instruments.map((i) => {
    const div = document.createElement('div');
    div.className = 'instrument ' + (i.up ? 'up' : 'down');
    div.dataset.instrument = i.name;
    const t = i.detector_temperature;
    const temperature = t.value_c === null ? 'not measured' :
      `${t.value_c.toFixed(1)} °C (band ${t.setpoint_c} ± ${t.band_c} °C${t.out_of_band ? ', OUT OF BAND' : ', in band'})`;
    div.innerHTML = `<h3><span class="state-dot"></span><span class="iname"></span> <span class="badge"></span></h3>
      <dl class="facts"><dt>State</dt><dd class="istate"></dd><dt>Last good poll</dt><dd class="ilast"></dd>
      <dt>Errors, last hour</dt><dd class="ihour"></dd><dt>Errors, last day</dt><dd class="iday"></dd>
      <dt>Detector temperature</dt><dd class="itemp"></dd><dt>Polls</dt><dd class="ipolls"></dd></dl>
      <table class="channels"><thead><tr><th scope="col">Channel</th><th scope="col">State</th>
      <th scope="col">Last good value</th><th scope="col">at</th><th scope="col">Errors, hour</th>
      <th scope="col">Errors, day</th></tr></thead><tbody></tbody></table>`;
    div.querySelector('.iname').textContent = i.name;
    div.querySelector('.badge').textContent = i.up ? 'up' : 'down';
    div.querySelector('.istate').textContent = i.state;
    div.querySelector('.ilast').textContent = i.last_ok ? localDateTime(new Date(i.last_ok)) : 'never';
    div.querySelector('.ihour').textContent = errorsText(i.errors_last_hour);
    div.querySelector('.iday').textContent = errorsText(i.errors_last_day);
    div.querySelector('.itemp').textContent = temperature;
    div.querySelector('.itemp').classList.toggle('bad', Boolean(t.out_of_band));
    div.querySelector('.ipolls').textContent = String(i.polls_total);
    div.querySelector('tbody').replaceChildren(...i.channels.map((c) => {
      const tr = document.createElement('tr');
      const cells = [`${c.name} (${c.role})`, c.state,
        c.last_ok_value === null ? '–' : `${Number(c.last_ok_value).toPrecision(4)} ${UNIT_WORDS[c.unit] || c.unit}`,
        c.last_ok ? localTime(new Date(c.last_ok), true) : '–',
        errorsText(c.errors_last_hour), errorsText(c.errors_last_day)];
      for (const text of cells) {
        const td = document.createElement('td');
        td.textContent = text;
        tr.appendChild(td);
      }
      tr.classList.toggle('bad', c.state !== 'ok');
      return tr;
    }));
    return div;
  }));
}
let healthAt = 0;
async function refreshHealth(force = false) {
  // At most every 5 s of real time: in virtual time minutes come ten a second.
  if (!force && performance.now() - healthAt < 5000) return;
  healthAt = performance.now();
  try {
    const status = await (await fetch('/api/v1/status')).json();
    showHealth(status);
  } catch (e) { /* the connection line says when the daemon is away */ }
}

// ---- The 3D body: three.js r111 (Debian's libjs-three) with its OrbitControls. -----------------
const viewer = (() => {
  const have3d = typeof THREE !== 'undefined' && THREE.OrbitControls;
  const canvas = $('viewer-canvas');
  const select = $('viewer-profile');
  let renderer, scene, camera, controls, mesh, geometry, body = null, doses = null, profile = null;
  let meshPosture = null, dosesMinute = null, loading = false, again = false;
  // The time slider: minutes since the profile's local midnight (day_start). Live, it follows
  // each new minute; moved back, the doses are the day replayed up to that minute by the server.
  const slider = $('viewer-time');
  let live = true, slideTimer = null, retryTimer = null, retries = 0, dayStartMs = null, liveMinuteMs = null;
  const state = {picks: 0, replays: 0};

  function init() {
    renderer = new THREE.WebGLRenderer({canvas, antialias: true, preserveDrawingBuffer: true});
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    scene = new THREE.Scene();
    scene.background = new THREE.Color(0x111418);
    camera = new THREE.PerspectiveCamera(30, 1, 0.05, 50);
    camera.position.set(0, 1.0, 4.2);
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const light = new THREE.DirectionalLight(0xffffff, 0.6);
    camera.add(light);  // a headlight: the side one looks at is lit, as in the PNG maps
    scene.add(camera);
    controls = new THREE.OrbitControls(camera, canvas);
    controls.target.set(0, 0.9, 0);
    controls.enablePan = false;
    controls.minDistance = 1.2;
    controls.maxDistance = 8;
    controls.addEventListener('change', draw);
    controls.update();
    resize();
    window.addEventListener('resize', resize);
    canvas.addEventListener('pointermove', (ev) => pick(ev.clientX, ev.clientY));
    canvas.addEventListener('pointerdown', (ev) => pick(ev.clientX, ev.clientY));
  }
  function resize() {
    const w = Math.max(200, canvas.clientWidth), h = Math.max(240, canvas.clientHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    draw();
  }
  function draw() { if (renderer) renderer.render(scene, camera); }

  // The engine's frame is z up and the body faces +y; three.js is y up. (x, y, z) -> (-x, z, y), a
  // rotation (no mirror), puts the body upright facing the camera on +z at the start.
  function buildMesh(m) {
    if (mesh) { scene.remove(mesh); geometry.dispose(); }
    geometry = new THREE.BufferGeometry();
    const p = m.positions_m, n = m.vertex_count;
    const positions = new Float32Array(3 * n);
    for (let i = 0; i < n; i++) {
      positions[3 * i] = -p[3 * i];
      positions[3 * i + 1] = p[3 * i + 2];
      positions[3 * i + 2] = p[3 * i + 1];
    }
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * n), 3));
    geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(m.triangles), 1));
    geometry.computeVertexNormals();
    mesh = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({vertexColors: THREE.VertexColors, side: THREE.DoubleSide}));
    scene.add(mesh);
    body = m;
    geometry.computeBoundingBox();
    const box = geometry.boundingBox;
    controls.target.set(0, (box.min.y + box.max.y) / 2, 0);
    controls.update();
  }
  // The scale's top: the hottest vertex made everything else one colour (3,791 J/m² on a palm, the
  // torso under 500 all purple), so by default it is the 99th percentile of the vertices' doses,
  // with the share above it said on the bar; `max` keeps the hottest vertex; `log` spans three
  // decades below it. The shared scale (all profiles) keeps the server's common top.
  function colour() {
    if (!mesh || !doses || doses.total_jm2.length !== body.vertex_count) return;
    const top = $('viewer-top').value, log = top === 'log';
    let max = sharedScale() ? doses.shared_scale_max_jm2 : doses.scale_max_jm2;
    if (!sharedScale() && top === 'p99') max = quantile(doses.total_jm2, 0.99) || max;
    max = max > 0 ? max : 1;
    const attr = geometry.getAttribute('color');
    const colours = $('viewer-colours').value;
    const map = colours === 'paper' ? paperColour : viridis;
    let above = 0;
    for (let i = 0; i < body.vertex_count; i++) {
      const v = doses.total_jm2[i];
      if (v > max) above++;
      const [r, g, b] = map(log ? logT(v, max) : v / max);
      attr.setXYZ(i, r, g, b);
    }
    attr.needsUpdate = true;
    drawScale($('viewer-scale'), max, colours, {log, clipped: above / body.vertex_count});
    draw();
    canvas.dataset.ready = '1';
    canvas.dataset.minute = doses.minute;
    canvas.dataset.profile = doses.profile;
  }
  const sliderMinuteMs = () => dayStartMs + Number(slider.value) * 60000;
  // The slider covers the profile's own day, so its times are the profile's clock (named when it
  // is not the station's).
  function profileTime(date, withDay) {
    const zone = (profile && profile.timezone) || stationZone;
    const o = withDay ? {weekday: 'short', day: 'numeric', month: 'short', hour: '2-digit', minute: '2-digit', hourCycle: 'h23'}
                      : {hour: '2-digit', minute: '2-digit', hourCycle: 'h23'};
    return zoned(o, zone).format(date).replace(',', '') + (zone === stationZone ? '' : ` (${zone})`);
  }
  // ISO 8601 without the milliseconds of toISOString.
  const isoMinute = (ms) => new Date(ms).toISOString().replace(/\.\d{3}Z$/, 'Z');
  function showTime() {
    const text = $('viewer-time-text');
    if (dayStartMs === null || liveMinuteMs === null) { text.textContent = ''; return; }
    const shown = live ? liveMinuteMs : sliderMinuteMs();
    // The doses are those at the end of the minute shown.
    const replayed = !live && doses && doses.replayed ? `, the day replayed from ${doses.minutes_added} stored minutes` : '';
    text.textContent = (live ? 'now: ' : '') + profileTime(new Date(shown + 60000), true) + replayed;
    $('viewer-live').disabled = live;
  }
  function setSliderRange() {
    if (dayStartMs === null || liveMinuteMs === null) return;
    const max = Math.max(0, Math.round((liveMinuteMs - dayStartMs) / 60000));
    slider.max = String(max);
    if (live || Number(slider.value) > max) slider.value = String(max);
    slider.disabled = false;
    showTime();
  }
  async function load() {
    if (!have3d || !profile) return;
    if (loading) { again = true; return; }
    loading = true;
    clearTimeout(retryTimer);
    try {
      const name = encodeURIComponent(profile.name);
      const at = live || dayStartMs === null ? '' : '?minute=' + encodeURIComponent(isoMinute(sliderMinuteMs()));
      const r = await fetch(`/api/v1/profiles/${name}/vertex-doses${at}`);
      // Another replay is running (the server says when to come back): try again, a few times.
      const wait = Number(r.headers.get('Retry-After'));
      if (r.status === 503 && at && wait > 0 && retries < 10) {
        retries++;
        $('viewer-time-text').textContent = 'replaying, one moment…';
        retryTimer = setTimeout(load, 1000 * wait);
        return;
      }
      retries = 0;
      if (!r.ok) throw new Error('doses: ' + ((await r.json().catch(() => ({}))).detail || 'HTTP ' + r.status));
      const d = await r.json();
      if (!body || meshPosture !== d.posture || body.profile !== profile.name) {
        const rm = await fetch(`/api/v1/profiles/${name}/mesh${at}`);
        if (!rm.ok) throw new Error('mesh: HTTP ' + rm.status);
        const m = await rm.json();
        meshPosture = m.posture;
        buildMesh(m);
        $('viewer-posture').textContent = m.posture === 'reference' ? 'standing (indoors then)' : `posture of “${m.posture}”`;
      }
      doses = d;
      if (d.replayed) state.replays++;
      else {
        dosesMinute = d.minute;
        if (d.day_start) dayStartMs = Date.parse(d.day_start);
      }
      colour();
      canvas.dataset.replayed = d.replayed ? '1' : '0';
      setSliderRange();
    } catch (e) {
      $('viewer-info').textContent = 'cannot load the body: ' + e;
    } finally {
      loading = false;
      if (again) { again = false; load(); }
    }
  }
  slider.addEventListener('input', () => {
    live = Number(slider.value) >= Number(slider.max);
    showTime();
    // Dragging asks once it pauses; the server replays from where it stopped or the hour before.
    clearTimeout(slideTimer);
    slideTimer = setTimeout(load, 150);
  });
  $('viewer-live').addEventListener('click', () => { live = true; setSliderRange(); load(); });

  // The zone under the pointer: the triangle hit, then its vertex nearest to the hit point.
  function zoneAt(clientX, clientY) {
    if (!mesh || !body) return null;
    const rect = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, camera);
    const hit = ray.intersectObject(mesh)[0];
    if (!hit) return null;
    const pos = geometry.getAttribute('position');
    let best = hit.face.a, bestD = Infinity;
    for (const v of [hit.face.a, hit.face.b, hit.face.c]) {
      const d = new THREE.Vector3(pos.getX(v), pos.getY(v), pos.getZ(v)).distanceToSquared(hit.point);
      if (d < bestD) { bestD = d; best = v; }
    }
    return {vertex: best, zone: body.zones[body.vertex_zone[best]]};
  }
  function pick(clientX, clientY) {
    const at = zoneAt(clientX, clientY);
    const info = $('viewer-info');
    if (!at || !profile) return null;
    // A replayed minute carries its own zone doses; live, they are the profile's of this minute.
    const replayed = Boolean(doses && doses.replayed);
    const z = (replayed ? doses.zones : profile.zones).find((q) => q.zone === at.zone);
    if (!z) return null;
    state.picks++;
    // The API's exposure ratio: the zone's dose over the ambient outdoor dose of the same minutes.
    const ambient = replayed ? doses.ambient_outdoor_jm2 : profile.ambient_outdoor_jm2;
    const ratio = z.exposure_ratio === undefined ? null : z.exposure_ratio;
    const share = (v) => (z.total_jm2 > 0 ? ` (${(100 * v / z.total_jm2).toFixed(0)} %)` : '');
    info.innerHTML = `<h3 class="pick-zone"></h3><dl class="facts">
      <dt class="pick-when"></dt><dd class="pick-dose"></dd><dt>U95</dt><dd class="pick-band"></dd><dt>SED</dt><dd class="pick-sed"></dd>
      <dt>Of a MED</dt><dd class="pick-med"></dd><dt>Exposure ratio</dt><dd class="pick-ratio"></dd>
      <dt>Direct</dt><dd class="pick-direct"></dd><dt>Diffuse</dt><dd class="pick-diffuse"></dd>
      <dt>Reflected</dt><dd class="pick-reflected"></dd><dt>This vertex</dt><dd class="pick-vertex"></dd></dl>`;
    info.querySelector('.pick-zone').textContent = zoneName(z.zone);
    info.querySelector('.pick-when').textContent =
      replayed ? 'Dose by ' + profileTime(new Date(Date.parse(doses.minute) + 60000), false) : 'Dose today';
    // The band of the day's budget: live, the loop's; at a replayed minute, the replay's over the
    // same minutes (the loop's U95 to the bit).
    const u95 = z.U95_jm2 === undefined || z.U95_jm2 === null ? null : z.U95_jm2;
    info.querySelector('.pick-dose').textContent = dose(z.total_jm2);
    info.querySelector('.pick-band').textContent = u95 === null ? '– (unknown)' :
      `± ${dose(u95)} (k = 2: ${dose(Math.max(0, z.total_jm2 - u95))} to ${dose(z.total_jm2 + u95)})`;
    info.dataset.u95Jm2 = u95 === null ? '' : String(u95);
    info.querySelector('.pick-sed').textContent = z.sed.toFixed(2) + ' SED';
    info.querySelector('.pick-med').textContent = roundedNotZero(z.percent_med, 0) + ' %';
    info.querySelector('.pick-ratio').textContent = ratio === null ? '– (not outdoors in the sun yet)' :
      `${exposureRatio(ratio)} of ${dose(ambient)} on a horizontal surface while outdoors`;
    info.dataset.exposureRatio = ratio === null ? '' : String(ratio);
    info.querySelector('.pick-direct').textContent = dose(z.direct_jm2) + share(z.direct_jm2);
    info.querySelector('.pick-diffuse').textContent = dose(z.diffuse_jm2) + share(z.diffuse_jm2);
    info.querySelector('.pick-reflected').textContent = dose(z.reflected_jm2) + share(z.reflected_jm2);
    info.querySelector('.pick-vertex').textContent = doses ? dose(doses.total_jm2[at.vertex]) : '–';
    info.dataset.zone = z.zone;
    info.dataset.totalJm2 = String(z.total_jm2);
    info.dataset.profile = profile.name;
    info.dataset.minute = replayed ? doses.minute : '';
    return {zone: z.zone, total_jm2: z.total_jm2, text: info.querySelector('.pick-dose').textContent,
            minute: replayed ? doses.minute : null};
  }

  select.addEventListener('change', () => {
    profile = lastProfiles.find((p) => p.name === select.value) || null;
    body = null;
    live = true;  // another profile's day (its own zone): back to now
    canvas.dataset.ready = '0';
    load();
  });
  $('shared-scale').addEventListener('change', () => { colour(); showProfiles(lastProfiles, lastMinute); });
  $('viewer-colours').addEventListener('change', () => colour());
  $('viewer-top').addEventListener('change', () => colour());

  if (have3d) {
    try { init(); } catch (e) { $('viewer-missing').hidden = false; $('viewer-missing').textContent = 'No 3D: ' + e; }
  } else {
    $('viewer-missing').hidden = false;
    document.querySelector('.viewer-body').hidden = true;
  }
  return {
    profilesChanged(profiles, minute) {
      if (select.options.length !== profiles.length) {
        select.replaceChildren(...profiles.map((p) => new Option(p.name.replace(/_/g, ' '), p.name)));
      }
      profile = profiles.find((p) => p.name === select.value) || profiles[0] || null;
      if (minute) liveMinuteMs = Date.parse(minute.time);
      setSliderRange();
      if (profile && minute && live && dosesMinute !== minute.time) load();
    },
    // For tests: show the doses at the end of a stored minute (ISO 8601), as moving the slider does.
    showMinute(iso) {
      if (dayStartMs === null) return false;
      slider.value = String(Math.round((Date.parse(iso) - dayStartMs) / 60000));
      slider.dispatchEvent(new Event('input'));
      return true;
    },
    // For tests and the inspector: the zone shown for a point of the screen, and turning the body.
    pickAt: pick,
    zoneAt,
    azimuthDeg: () => (controls ? controls.getAzimuthalAngle() * 180 / Math.PI : null),
    state,
  };
})();
window.uvdoseViewer = viewer;

// ---- History: a date, a view (day, week, month, year), read from the archive in pages. -----------
const historyView = {rows: [], columns: []};  // what the history shows: its table and chart
// A zone's column: the profile and zone as people say them, and the unit.
const zoneColumn = (profile, z) => `${profile.replace(/_/g, ' ')}: ${zoneName(z)} (J/m²)`;
// Round steps for an axis from 0 to at least `max`: 1, 2 or 5 times a power of ten, about `count`
// of them; the last tick is the axis' top (the plot scales to it, so every value is under it).
function axisTicks(max, count) {
  const raw = max / Math.max(1, count), p = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * p).find((v) => v >= raw);
  const ticks = [0];
  while (ticks[ticks.length - 1] < max * (1 - 1e-12)) ticks.push(Number((ticks.length * step).toPrecision(12)));
  return ticks;
}
// A value axis at x = `at` (left or right of the plot): ticks, labels, grid lines and its title.
function drawAxis(ctx, {at, side, top, h, w, left, max, title, colour, grid}) {
  const ticks = axisTicks(max, h < 150 ? 3 : 5);
  ctx.save();
  ctx.font = '11px system-ui, sans-serif';
  ctx.fillStyle = colour;
  ctx.strokeStyle = '#e3e6ea';
  ctx.lineWidth = 1;
  for (const v of ticks) {
    const y = top + h - h * v / max;
    if (grid) { ctx.beginPath(); ctx.moveTo(left, Math.round(y) + 0.5); ctx.lineTo(left + w, Math.round(y) + 0.5); ctx.stroke(); }
    const label = String(v), lw = ctx.measureText(label).width;
    ctx.fillText(label, side === 'left' ? at - lw - 4 : at + 4, y + 4);
  }
  ctx.strokeStyle = '#8a929c';
  ctx.beginPath(); ctx.moveTo(Math.round(at) + 0.5, top); ctx.lineTo(Math.round(at) + 0.5, top + h); ctx.stroke();
  const tw = ctx.measureText(title).width;
  ctx.fillText(title, side === 'left' ? Math.max(1, at - tw / 2) : Math.min(at + w, at - tw / 2), top - 6);
  ctx.restore();
  return ticks;
}
function isoDay(d) { return d.toISOString().slice(0, 10); }
function addDays(day, n) { const d = new Date(day + 'T00:00:00Z'); d.setUTCDate(d.getUTCDate() + n); return isoDay(d); }
// The days a view shows around `day`: the week ending on it, its calendar month or year (not past today).
function historyRange(view, day, today) {
  let from = day, to = day;
  if (view === 'week') from = addDays(day, -6);
  if (view === 'month') { from = day.slice(0, 8) + '01'; to = addDays(addDays(from, 31).slice(0, 8) + '01', -1); }
  if (view === 'year') { from = day.slice(0, 4) + '-01-01'; to = day.slice(0, 4) + '-12-31'; }
  if (today && to > today) to = today;
  return {from, to: to < from ? from : to};
}
// Every page of a paged answer: `next_offset` until null (a year of days is four pages).
async function allPages(url, key) {
  const out = [];
  for (let offset = 0; offset !== null;) {
    const r = await fetch(url + (url.includes('?') ? '&' : '?') + 'offset=' + offset);
    if (!r.ok) throw new Error((await r.json()).detail || 'HTTP ' + r.status);
    const j = await r.json();
    out.push(...j[key]);
    offset = j.next_offset;
  }
  return out;
}
async function showHistory() {
  const view = $('history-view').value, day = $('history-date').value, profile = $('history-profile').value;
  if (!day) return;
  const today = lastMinute ? stationDay(new Date(lastMinute.time)) : null;
  const {from, to} = historyRange(view, day, today);
  $('history-range').textContent = `loading ${from} to ${to}…`;
  try {
    let rows, columns;
    if (view === 'day') {
      // A day of minutes of the station's local day: the UTC days around it, kept by station day.
      const minutes = (await allPages(`/api/v1/history?from=${addDays(day, -1)}&to=${addDays(day, 2)}&limit=1440`, 'minutes'))
          .filter((m) => stationDay(new Date(m.time)) === day);
      // The profile's five most exposed zones through the day, minute by minute, replayed by the
      // server from the stored minutes (the dose from the profile's local midnight to each minute's end).
      let zoneColumns = [];
      const zoneAt = new Map();
      if (profile) {
        const r = await fetch(`/api/v1/profiles/${encodeURIComponent(profile)}/day-doses?day=${day}&every=1`);
        if (r.ok) {
          const dd = await r.json();
          const last = (z) => dd.total_jm2[z][dd.total_jm2[z].length - 1] || 0;
          zoneColumns = Object.keys(dd.total_jm2).sort((a, b) => last(b) - last(a)).slice(0, 5);
          dd.times.forEach((t, i) => zoneAt.set(Date.parse(t) - 60000, zoneColumns.map((z) => dd.total_jm2[z][i])));
        } else if (r.status !== 400) {  // 400: a day not begun for the profile; anything else is said
          throw new Error('zone doses: ' + ((await r.json()).detail || 'HTTP ' + r.status));
        }
      }
      columns = ['Time (station)', 'Status', 'UV index', 'Global (W/m²)', 'Diffuse (W/m²)', 'Direct normal (W/m²)',
        ...zoneColumns.map((z) => zoneColumn(profile, z))];
      rows = minutes.map((m) => [localTime(new Date(m.time)), m.status, m.uvi === null ? '' : m.uvi.toFixed(2),
        m.components.global_wm2.toFixed(4), m.components.diffuse_wm2.toFixed(4), m.components.direct_normal_wm2.toFixed(4),
        ...(zoneAt.get(m.minute_utc_s * 1000) || zoneColumns.map(() => undefined)).map((v) => (v === undefined ? '' : v.toFixed(1)))]);
      historyView.chart = minutes.map((m) => ({x: localHour(m.minute_utc_s), uvi: m.components.global_wm2 * 40}));
    } else {
      const days = await allPages(`/api/v1/station-days?from=${from}&to=${to}&limit=100`, 'days');
      const doses = profile ? (await (await fetch(`/api/v1/daily?from=${from}&to=${to}&profile=${encodeURIComponent(profile)}`)).json()).doses : [];
      // The profile's five zones with the most dose over the range, a column each.
      const byZone = new Map();
      for (const d of doses) byZone.set(d.zone, (byZone.get(d.zone) || 0) + d.total_jm2);
      const zones = [...byZone.entries()].sort((a, b) => b[1] - a[1]).slice(0, 5).map(([z]) => z);
      const doseOf = new Map(doses.map((d) => [d.local_day + '|' + d.zone, d.total_jm2]));
      columns = ['Day (station)', 'Minutes', 'Horizontal dose (SED)', 'Peak UV index', ...zones.map((z) => zoneColumn(profile, z))];
      rows = days.map((d) => [d.day, String(d.minutes), d.horizontal_dose_sed.toFixed(2),
        d.peak_uvi === null ? '' : d.peak_uvi.toFixed(1), ...zones.map((z) => (doseOf.get(d.day + '|' + z) || 0).toFixed(1))]);
      // On a calendar axis: a day without minutes is a gap, not a bar of zero (the API lists the
      // days with minutes only), and a day without a UV index has no dot (not a dot at 0).
      const dayIndex = (day) => Math.round((Date.parse(day + 'T00:00:00Z') - Date.parse(from + 'T00:00:00Z')) / 86400e3);
      historyView.slots = dayIndex(to) + 1;
      historyView.from = from;
      historyView.chart = days.map((d) => ({x: dayIndex(d.day), sed: d.horizontal_dose_sed, uvi: d.peak_uvi, day: d.day}));
    }
    historyView.rows = rows;
    historyView.columns = columns;
    historyView.view = view;
    $('history-range').textContent = `${from} to ${to} (${$('history-view').value}), station days in ${stationZone}`;
    drawHistory();
    const thead = $('history-table').querySelector('thead'), tbody = $('history-table').querySelector('tbody');
    const tr = document.createElement('tr');
    for (const c of columns) { const th = document.createElement('th'); th.scope = 'col'; th.textContent = c; tr.appendChild(th); }
    thead.replaceChildren(tr);
    // A day's 1,440 minutes are in the CSV; the table shows every tenth.
    const shown = view === 'day' ? rows.filter((_, i) => i % 10 === 0) : rows;
    tbody.replaceChildren(...shown.map((r) => {
      const row = document.createElement('tr');
      for (const v of r) { const td = document.createElement('td'); td.textContent = v; row.appendChild(td); }
      return row;
    }));
    const csv = [columns, ...rows].map((r) => r.map((v) => (/[",\n]/.test(v) ? '"' + v.replace(/"/g, '""') + '"' : v)).join(',')).join('\n') + '\n';
    const link = $('history-csv');
    if (link.href.startsWith('blob:')) URL.revokeObjectURL(link.href);
    link.href = URL.createObjectURL(new Blob([csv], {type: 'text/csv'}));
    link.download = `uvdose-${view}-${from}-${to}.csv`;
    link.hidden = false;
    $('history-chart').dataset.points = String(historyView.chart.length);
  } catch (e) {
    $('history-range').textContent = 'cannot load the history: ' + e.message;
  }
}
function drawHistory() {
  const c = $('history-chart');
  const ratio = window.devicePixelRatio || 1;
  const cssW = Math.max(280, c.clientWidth || 800), cssH = cssW < 500 ? 190 : 250;
  c.width = Math.round(cssW * ratio);
  c.height = Math.round(cssH * ratio);
  c.style.height = cssH + 'px';
  const ctx = c.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, cssW, cssH);
  const points = historyView.chart || [];
  if (!points.length) return;
  const left = 44, right = 44, top = 34, bottom = 24, w = cssW - left - right, h = cssH - top - bottom;
  ctx.font = '12px system-ui, sans-serif';
  ctx.fillStyle = '#4a525c';
  if (historyView.view === 'day') {
    const max = axisTicks(Math.max(4, ...points.map((p) => p.uvi)), 5).at(-1);
    const x = (hr) => left + w * hr / 24, y = (u) => top + h - h * u / max;
    const ticks = drawAxis(ctx, {at: left, side: 'left', top, h, w, left, max, title: 'UV index', colour: '#6b49c8', grid: true});
    c.dataset.axis = ticks.join(' ');
    ctx.strokeStyle = '#6b49c8';
    ctx.lineWidth = 2;
    ctx.beginPath();
    points.forEach((p, i) => (i ? ctx.lineTo(x(p.x), y(p.uvi)) : ctx.moveTo(x(p.x), y(p.uvi))));
    ctx.stroke();
    ctx.fillStyle = '#4a525c';
    for (let hr = 0; hr <= 24; hr += cssW < 500 ? 6 : 3) {
      const label = String(hr).padStart(2, '0') + ':00', lw = ctx.measureText(label).width;
      ctx.fillText(label, Math.min(cssW - lw - 1, Math.max(1, x(hr) - lw / 2)), cssH - 6);
    }
    ctx.fillText(`━ UV index, from the global irradiance (station time, ${stationZone})`, left, 12);
    return;
  }
  // Days: bars of the horizontal dose (SED, left axis), dots of the peak UV index (right axis),
  // each day at its place on the calendar.
  const maxSed = axisTicks(Math.max(1, ...points.map((p) => p.sed)), 5).at(-1);
  const maxUvi = axisTicks(Math.max(4, ...points.map((p) => p.uvi || 0)), 5).at(-1);
  const slots = Math.max(historyView.slots || points.length, 1), slot = w / slots;
  const sedTicks = drawAxis(ctx, {at: left, side: 'left', top, h, w, left, max: maxSed, title: 'SED', colour: '#2f6fd6', grid: true});
  const uviTicks = drawAxis(ctx, {at: left + w, side: 'right', top, h, w, left, max: maxUvi, title: 'UVI', colour: '#d8001d', grid: false});
  c.dataset.axis = sedTicks.join(' ') + ' | ' + uviTicks.join(' ');
  ctx.fillStyle = '#2f6fd6';
  for (const p of points) {
    const bh = h * p.sed / maxSed;
    ctx.fillRect(left + p.x * slot + slot * 0.15, top + h - bh, Math.max(1, slot * 0.7), bh);
  }
  ctx.fillStyle = '#d8001d';
  for (const p of points) {
    if (p.uvi === null || p.uvi === undefined) continue;
    ctx.beginPath();
    ctx.arc(left + (p.x + 0.5) * slot, top + h - h * p.uvi / maxUvi, Math.min(4, Math.max(1.5, slot / 4)), 0, 2 * Math.PI);
    ctx.fill();
  }
  ctx.fillStyle = '#4a525c';
  ctx.fillText('■ horizontal dose (SED, left)', left, 12);
  const note = '● peak UV index (right)';
  ctx.fillText(note, cssW - ctx.measureText(note).width - 4, 12);
  // Dates under the calendar: every few days (a month), the first of each month (a year).
  const every = Math.ceil(slots / Math.max(1, Math.floor(w / 60)));
  for (let i = 0; i < slots; i += every) {
    const label = addDays(historyView.from, i).slice(5), lw = ctx.measureText(label).width;
    ctx.fillText(label, Math.min(cssW - lw - 1, Math.max(1, left + (i + 0.5) * slot - lw / 2)), cssH - 6);
  }
}
$('history-form').addEventListener('submit', (ev) => { ev.preventDefault(); showHistory(); });
window.addEventListener('resize', () => drawHistory());

async function loadToday() {
  const status = await (await fetch('/api/v1/status')).json();
  stationZone = status.station.timezone;
  if (status.clock && status.clock.virtual) clockNote = `virtual clock, ${status.clock.speed}× real time`;
  $('station-name').textContent = 'uvdose · ' + status.station.name;
  $('station-place').textContent = `${status.station.latitude_deg.toFixed(3)}°, ${status.station.longitude_deg.toFixed(3)}°, ` +
      `${status.station.elevation_m} m · ${stationZone}`;
  document.title = 'uvdose: ' + status.station.name;
  showHealth(status);
  fetch('/api/v1/quality-flags').then((r) => r.json()).then((j) => { flagLegend = j.flags; showLegend(); }).catch(() => {});
  const hist = await (await fetch('/api/v1/history?limit=1440')).json();
  // Today is the station's local day of its last minute, not the UTC date.
  const today = hist.minutes.length ? stationDay(new Date(hist.minutes[hist.minutes.length - 1].time)) : null;
  for (const m of hist.minutes) if (stationDay(new Date(m.time)) === today) addToCurve(m);
  const {profiles, shared_scale_max_jm2} = await (await fetch('/api/v1/profiles')).json();
  const current = await fetch('/api/v1/current');
  const minute = current.ok ? await current.json() : null;
  if (minute) showMinute(minute);
  showProfiles(profiles, minute, shared_scale_max_jm2);
  $('history-profile').replaceChildren(new Option('(station only)', ''),
      ...profiles.map((p) => new Option(p.name.replace(/_/g, ' '), p.name)));
  if (minute) {
    $('history-date').value = stationDay(new Date(minute.time));
    showHistory();  // the week to today: a page of seven days
  }
  showSignIn();
  refreshAlerts();
}

// `?live=0` leaves the event stream closed: a headless browser taking a picture of the page
// (chromium --headless --screenshot --virtual-time-budget) waits for the network to go quiet,
// which an open stream never does.
const liveStream = new URLSearchParams(location.search).get('live') !== '0';
function follow() {
  if (!liveStream) { $('connection').textContent = 'snapshot (not live)'; return; }
  const es = new EventSource('/api/v1/events');
  const main = document.querySelector('main');
  es.onopen = () => { $('connection').textContent = 'live'; };
  es.onerror = () => { $('connection').textContent = 'reconnecting…'; };
  es.addEventListener('minute', (ev) => {
    const {minute, profiles} = JSON.parse(ev.data);
    showMinute(minute);
    showProfiles(profiles, minute);
    refreshHealth();
    // Counters for tests and for anyone checking that the page follows the stream.
    main.dataset.minuteEvents = String(Number(main.dataset.minuteEvents) + 1);
    if (minute) main.dataset.lastMinute = String(minute.minute_utc_s);
    $('connection').textContent = 'live';
  });
  // A new alert, or alerts acknowledged by any client: read the list again.
  es.addEventListener('alert', () => refreshAlerts());
}

window.addEventListener('resize', scheduleDraw);
loadToday().catch((e) => { $('connection').textContent = 'cannot load: ' + e; }).finally(follow);
