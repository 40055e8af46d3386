// uvdose dashboard: loads the state once from the JSON API, then follows /api/v1/events.
// No libraries: the page must work from the daemon's own files with nothing fetched elsewhere.
'use strict';

// A token given once in the page's address (/?token=...) moves to a same-site cookie, which every
// request of the page (fetch, images, the event stream) carries; the API refuses tokens in URLs.
const urlToken = new URLSearchParams(location.search).get('token');
if (urlToken) {
  document.cookie = 'uvdose_token=' + encodeURIComponent(urlToken) + '; path=/; SameSite=Strict';
  history.replaceState(null, '', location.pathname);
}
const $ = (id) => document.getElementById(id);
const fmt = (v, digits = 3) => (v === null || v === undefined) ? '–' : Number(v).toFixed(digits);
const curve = [];  // today's minutes: {t, g, d, b} in W/m2
let lastDay = null;
let stationZone;   // IANA zone of the station: times are shown in the station's local time

// Times as the station's clock shows them, whatever the browser's own zone is.
function localTime(date, withSeconds = false) {
  const o = {hour: '2-digit', minute: '2-digit', hourCycle: 'h23', timeZone: stationZone};
  if (withSeconds) o.second = '2-digit';
  try { return date.toLocaleTimeString([], o); } catch (e) { delete o.timeZone; return date.toLocaleTimeString([], o); }
}
// Hour (0..24, fractional) of an instant in the station's zone, for the chart's axis.
function localHour(t) {
  const parts = new Intl.DateTimeFormat('en-GB', {hour: 'numeric', minute: 'numeric', hourCycle: 'h23',
    timeZone: stationZone}).formatToParts(new Date(t * 1000));
  const get = (type) => Number(parts.find((p) => p.type === type).value);
  return get('hour') + get('minute') / 60;
}

// WHO categories are defined on the UV index rounded to an integer (Global Solar UV Index, 2002).
const WHO_BANDS = [
  {max: 2, name: 'Low', colour: '#289500', text: '#fff', advice: 'No protection needed.'},
  {max: 5, name: 'Moderate', colour: '#f7e400', text: '#1b1f24', advice: 'Protection needed: shade at midday, shirt, sunscreen, hat.'},
  {max: 7, name: 'High', colour: '#f85900', text: '#fff', advice: 'Protection needed: shade at midday, shirt, sunscreen, hat.'},
  {max: 10, name: 'Very high', colour: '#d8001d', text: '#fff', advice: 'Extra protection: avoid being outside at midday.'},
  {max: Infinity, name: 'Extreme', colour: '#6b49c8', text: '#fff', advice: 'Extra protection: avoid being outside at midday.'},
];
const uviBand = (uvi) => WHO_BANDS.find((b) => Math.round(uvi) <= b.max);

function showMinute(m) {
  if (!m) return;
  const uvi = m.uvi;
  const box = $('uvi-box');
  const pointer = $('uvi-pointer');
  if (uvi === null) {
    $('uvi-value').textContent = '–';
    $('uvi-band').textContent = m.status;
    box.style.background = '#888';
    box.style.color = '#fff';
    box.setAttribute('aria-label', 'UV index unknown this minute (' + m.status + ')');
    pointer.hidden = true;
    $('uvi-advice').textContent = '';
  } else {
    const band = uviBand(uvi);
    $('uvi-value').textContent = uvi.toFixed(1);
    $('uvi-band').textContent = band.name;
    box.style.background = band.colour;
    box.style.color = band.text;
    box.setAttribute('aria-label', `UV index ${uvi.toFixed(1)}, ${band.name}`);
    // The scale's five bands have equal widths; the pointer sits inside the band of the rounded UVI.
    const i = WHO_BANDS.indexOf(band);
    const lo = i ? WHO_BANDS[i - 1].max + 0.5 : 0, hi = Number.isFinite(band.max) ? band.max + 0.5 : 14;
    const within = Math.min(1, Math.max(0, (uvi - lo) / (hi - lo)));
    pointer.hidden = false;
    pointer.style.left = (100 * (i + within) / WHO_BANDS.length) + '%';
    $('uvi-scale').setAttribute('aria-valuenow', uvi.toFixed(1));
    $('uvi-scale').setAttribute('aria-valuetext', `${uvi.toFixed(1)}, ${band.name}`);
    $('uvi-advice').textContent = band.advice;
  }
  const when = new Date(m.time);
  $('minute-time').textContent = 'at ' + localTime(when);
  $('minute-time').setAttribute('title', m.time);
  $('sun-elevation').textContent = fmt(m.sun.elevation_deg, 1) + '°' + (m.sun.elevation_deg < 0 ? ' (night)' : '');
  $('sun-azimuth').textContent = fmt(m.sun.azimuth_deg, 0) + '°';
  $('global').textContent = fmt(m.components.global_wm2, 4) + ' W/m²';
  $('diffuse').textContent = fmt(m.components.diffuse_wm2, 4) + ' W/m²';
  $('direct').textContent = fmt(m.components.direct_normal_wm2, 4) + ' W/m²';
  $('quality').textContent = m.status + (m.flags ? ' · quality flags 0x' + m.flags.toString(16) : '');
  addToCurve(m);
}

function addToCurve(m) {
  const day = m.time.slice(0, 10);
  if (lastDay && day !== lastDay) curve.length = 0;
  lastDay = day;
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
  const w = cssW, h = cssH, left = 34, right = 10, top = 24, bottom = 26;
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
  const hourStep = w < 500 ? 4 : 2;
  for (let hr = Math.ceil(h0 / hourStep) * hourStep; hr <= h1; hr += hourStep) {
    ctx.beginPath(); ctx.moveTo(x(hr), h - bottom); ctx.lineTo(x(hr), h - bottom + 4); ctx.stroke();
    ctx.fillText(String(hr).padStart(2, '0') + ':00', x(hr) - 16, h - 8);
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
  // minute's global irradiance times 60 s; 1 SED = 100 J/m2).
  $('uvi-peak').textContent = `${(peak.g * 40).toFixed(1)} at ${localTime(new Date(peak.t * 1000))}`;
  const horizontal_jm2 = curve.reduce((sum, p) => sum + p.g * 60, 0);
  $('horizontal-dose').textContent = `${(horizontal_jm2 / 100).toFixed(1)} SED (${horizontal_jm2.toFixed(0)} J/m²)`;
}

// Dose as text: tenths below 100 J/m2, so that a morning's slow growth is visible.
const dose = (jm2) => (jm2 < 100 ? jm2.toFixed(1) : jm2.toFixed(0)) + ' J/m²';
const zoneName = (z) => z.replace(/_/g, ' ');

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
          <img alt="" data-view="front" width="240" height="480">
          <img alt="" data-view="back" width="240" height="480">
          <figcaption>front · back</figcaption>
        </figure>
        <div class="zone-lists">
          <ul class="zones top"></ul>
          <details class="more"><summary></summary><ul class="zones rest"></ul></details>
        </div>
      </div>`;
    card.querySelector('.zones.top').setAttribute('aria-label', 'Most exposed zones, ' + p.name);
    card.querySelector('.zones.rest').setAttribute('aria-label', 'Other zones, ' + p.name);
    $('profiles').appendChild(card);
    for (const img of card.querySelectorAll('.maps img')) {
      img.alt = `False-colour map of today's dose on the ${p.name} mannequin, ${img.dataset.view} view`;
    }
  }
  card.querySelector('h2').textContent = p.name.replace(/_/g, ' ');
  card.querySelector('.meta').textContent = `${p.description || ''} Skin type ${p.skin_type} (MED ${p.med_jm2} J/m²).`;
  card.querySelector('.state').textContent = p.outdoors ? 'Outdoors now: ' + p.period : 'Indoors now';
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
  next.decode().then(() => { img.src = url; settle(true); }, () => settle(false));
}

function showProfiles(profiles, minute) {
  for (const p of profiles) {
    const card = profileCard(p);
    for (const img of card.querySelectorAll('.maps img')) {
      loadMap(img, (`/api/v1/profiles/${encodeURIComponent(p.name)}/map.png?view=${img.dataset.view}` +
                             `&m=${minute ? minute.minute_utc_s : 0}`));
    }
    const rows = [];
    const zones = [...p.zones].sort((a, b) => b.total_jm2 - a.total_jm2);
    for (const z of zones) {
      const threshold = z.thresholds.length ? Math.min(...z.thresholds.map((t) => t.threshold_jm2)) : p.med_jm2;
      const scale = Math.max(threshold, z.total_jm2) * 1.1;
      const li = document.createElement('li');
      li.dataset.zone = z.zone;
      li.dataset.totalJm2 = String(z.total_jm2);
      li.innerHTML = `<span class="name"></span><span class="bar" role="meter" aria-valuemin="0"><span class="fill"></span><span class="mark"></span></span><span class="value"></span><span class="ttt"></span>`;
      li.querySelector('.name').textContent = zoneName(z.zone);
      const bar = li.querySelector('.bar');
      const percent = 100 * z.total_jm2 / threshold;
      bar.setAttribute('aria-valuemax', threshold.toFixed(0));
      bar.setAttribute('aria-valuenow', z.total_jm2.toFixed(1));
      bar.setAttribute('aria-label', `${zoneName(z.zone)}: ${dose(z.total_jm2)}, ${percent.toFixed(0)} % of its ` +
                       `threshold of ${threshold.toFixed(0)} J/m², ${z.percent_med.toFixed(0)} % of a MED`);
      const fill = li.querySelector('.fill');
      fill.style.width = (100 * z.total_jm2 / scale) + '%';
      fill.classList.toggle('over', z.total_jm2 >= threshold);
      fill.classList.toggle('near', z.total_jm2 < threshold && z.total_jm2 >= 0.75 * threshold);
      li.querySelector('.mark').style.left = (100 * threshold / scale) + '%';
      li.querySelector('.value').textContent = dose(z.total_jm2);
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
}
const TOP_ZONES = 8;

function duration(minutes) {
  const m = Math.round(minutes);
  if (m < 1) return 'under a minute';
  return m < 60 ? `${m} min` : `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
}

let alertsInFlight = null;
function refreshAlerts() {
  // Alerts come in bursts (one per zone); one request answers all of a burst.
  if (alertsInFlight) return alertsInFlight;
  alertsInFlight = (async () => {
    try {
      const r = await fetch('/api/v1/alerts?active=1&limit=50');
      const {alerts} = await r.json();
      const ul = $('alerts');
      const items = alerts.map((a) => {
        const li = document.createElement('li');
        li.className = 'alert ' + a.kind;
        const time = document.createElement('time');
        time.dateTime = a.time;
        time.textContent = localTime(new Date(a.time));
        li.append(time, ' ', a.message);
        return li;
      });
      if (!items.length) {
        const li = document.createElement('li');
        li.className = 'none';
        li.textContent = 'none';
        items.push(li);
      }
      ul.replaceChildren(...items);
      $('alert-count').textContent = String(alerts.length);
      $('alert-count').classList.toggle('some', alerts.length > 0);
    } catch (e) {
      /* the connection line says when the daemon is away */
    } finally {
      alertsInFlight = null;
    }
  })();
  return alertsInFlight;
}

async function loadToday() {
  const status = await (await fetch('/api/v1/status')).json();
  stationZone = status.station.timezone;
  $('station-name').textContent = 'uvdose · ' + status.station.name;
  $('station-place').textContent = `${status.station.latitude_deg.toFixed(3)}°, ${status.station.longitude_deg.toFixed(3)}°, ` +
      `${status.station.elevation_m} m · ${stationZone}`;
  document.title = 'uvdose: ' + status.station.name;
  const hist = await (await fetch('/api/v1/history?limit=1440')).json();
  const today = hist.minutes.length ? hist.minutes[hist.minutes.length - 1].time.slice(0, 10) : null;
  for (const m of hist.minutes) if (m.time.slice(0, 10) === today) addToCurve(m);
  const {profiles} = await (await fetch('/api/v1/profiles')).json();
  const current = await fetch('/api/v1/current');
  const minute = current.ok ? await current.json() : null;
  if (minute) showMinute(minute);
  showProfiles(profiles, minute);
  refreshAlerts();
}

function follow() {
  const es = new EventSource('/api/v1/events');
  const main = document.querySelector('main');
  es.onopen = () => { $('connection').textContent = 'live'; };
  es.onerror = () => { $('connection').textContent = 'reconnecting…'; };
  es.addEventListener('minute', (ev) => {
    const {minute, profiles} = JSON.parse(ev.data);
    showMinute(minute);
    showProfiles(profiles, minute);
    // Counters for tests and for anyone checking that the page follows the stream.
    main.dataset.minuteEvents = String(Number(main.dataset.minuteEvents) + 1);
    if (minute) main.dataset.lastMinute = String(minute.minute_utc_s);
    $('connection').textContent = 'live · updated ' + localTime(new Date(), true);
  });
  es.addEventListener('alert', () => refreshAlerts());
}

window.addEventListener('resize', scheduleDraw);
loadToday().catch((e) => { $('connection').textContent = 'cannot load: ' + e; }).finally(follow);
