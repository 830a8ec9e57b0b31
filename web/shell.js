// The page around the WebAssembly studio (app/web_main.cpp): Emscripten's Module settings, the
// #preset=NAME link, downloads, the file picker and drag-and-drop, and window.phstudio, the hook that
// tests and lecture pages use (web/README.md). Plain browser JavaScript, no build step.
'use strict';
(function () {
  const canvas = document.getElementById('canvas');
  const status = document.getElementById('status');

  // The preset of #preset=NAME (percent-decoded; a malformed escape is passed on as typed, and the
  // studio then says there is no such preset).
  function presetOfHash() {
    const m = /(?:^#|&)preset=([^&]*)/.exec(location.hash);
    if (!m) return null;
    try {
      return decodeURIComponent(m[1]);
    } catch (e) {
      return m[1];
    }
  }

  // A string into the WebAssembly heap as UTF-8 (malloc'ed: scenes may be larger than the stack), for
  // f(ptr). TextEncoder turns a lone surrogate into U+FFFD instead of merging it with its neighbour.
  const encoder = new TextEncoder();
  function withString(text, f) {
    const bytes = encoder.encode(text);
    const p = Module._malloc(bytes.length + 1);
    try {
      Module.HEAPU8.set(bytes, p);
      Module.HEAPU8[p + bytes.length] = 0;
      return f(p);
    } finally {
      Module._free(p);
    }
  }

  // A scene or a script as JSON text: a string as it is, an object checked first, so that NaN or
  // Infinity (which JSON.stringify would turn into null) is named, not misreported.
  function jsonText(value, what) {
    if (typeof value === 'string') return value;
    if (value === null || typeof value !== 'object')
      throw new Error(`${what}: needs JSON text or an object, got ${value === null ? 'null' : typeof value}`);
    const walk = (v, path) => {
      if (typeof v === 'number' && !Number.isFinite(v)) throw new Error(`${path}: must be a finite number, got ${v}`);
      if (typeof v === 'bigint') throw new Error(`${path}: must be a number, got a BigInt`);
      if (v && typeof v === 'object') for (const k of Object.keys(v)) walk(v[k], Array.isArray(v) ? `${path}[${k}]` : path ? `${path}.${k}` : k);
    };
    walk(value, '');
    return JSON.stringify(value);
  }

  function show(text) {
    status.textContent = text;
    status.hidden = false;
  }

  // What the C++ side asks of the page.
  window.phstudioPage = {
    download(name, text) {
      save(new Blob([text], { type: name.endsWith('.json') ? 'application/json' : 'text/csv' }), name);
    },
    pickFile() { picker.click(); },
    message(text) { console.info('phstudio: ' + text); },
    // Copy camera: the system's clipboard too, where the page may write it (a secure page, or a grant)
    clipboardWrite(text) {
      try {
        navigator.clipboard?.writeText(text).catch(() => {});
      } catch (e) { /* no clipboard: the studio keeps its own */ }
    },
    // File > Export video (WebM): start (true) or stop and download (false); whether it records
    recordWebm(start) {
      try {
        if (start) video.start();
        else video.stop(true).catch((e) => notice(e.message));
      } catch (e) {
        notice(e.message);
      }
    },
    recording: () => video.recording(),
    // F12 / File > Download screenshot: the studio's RGBA pixels (straight alpha) encoded by the browser
    downloadPng(pixels, w, h, name) {
      const c = document.createElement('canvas');
      c.width = w, c.height = h;
      c.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(pixels), w, h), 0, 0);
      c.toBlob((blob) => {
        if (!blob) return notice(`the browser could not encode a ${w} x ${h} PNG`);
        save(blob, name);
      }, 'image/png');
    },
  };

  // Video (issue 21): the canvas as WebM, encoded by the browser itself: canvas.captureStream gives its
  // frames as it is drawn, MediaRecorder encodes them (VP9, else VP8), and stopping hands the file to
  // the user as a download (phstudio.webm). The studio plays the run while it records (File > Export
  // video (WebM)); window.phstudio.recordVideo / stopVideo are the same for lecture pages and tests.
  // A notice of the page's own, in the studio's status bar and log (and the console).
  function notice(text) {
    console.info('phstudio: ' + text);
    if (window.phstudio) withString(text, (p) => Module._phstudio_notify(p));
  }

  const video = {
    recorder: null, chunks: [], done: null, started: 0, stopping: false,
    recording() { return this.recorder !== null && this.recorder.state === 'recording'; },
    start(fps = 30) {
      if (this.recorder) throw new Error('already recording a video');
      if (typeof MediaRecorder === 'undefined' || !canvas.captureStream) throw new Error('this browser cannot record the canvas (no MediaRecorder)');
      const type = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8', 'video/webm'].find((t) => MediaRecorder.isTypeSupported(t));
      if (!type) throw new Error('this browser cannot record WebM');
      if (!(Number.isFinite(fps) && fps >= 1 && fps <= 120)) throw new Error(`recordVideo: fps must be from 1 to 120, got ${fps}`);
      const recorder = new MediaRecorder(canvas.captureStream(fps), { mimeType: type, videoBitsPerSecond: 8e6 });
      const chunks = [];
      let why = null;  // why the browser stopped it (an encoder error, the canvas's track ended), null: stop() did
      this.chunks = chunks, this.stopping = false;
      recorder.ondataavailable = (e) => { if (e.data && e.data.size > 0) chunks.push(e.data); };
      // The browser may stop a recording itself: an error (then it stops), or the stream's track ended
      // (a recorder whose tracks all ended stops). Either way it is over: the recorder is cleared so that
      // the next Export video starts a new one, and what was recorded is downloaded.
      recorder.onerror = (e) => {
        why = `an error: ${e.error?.message || e.error?.name || 'the encoder failed'}`;
        if (recorder.state !== 'inactive') recorder.stop();
      };
      recorder.stream.getVideoTracks().forEach((t) => t.addEventListener('ended', () => {
        why ??= 'the canvas stream ended';
        if (recorder.state !== 'inactive') recorder.stop();
      }));
      const started = performance.now();
      this.done = new Promise((resolve) => {
        recorder.onstop = () => {
          const blob = new Blob(chunks, { type: 'video/webm' });
          recorder.stream.getTracks().forEach((t) => t.stop());
          if (this.recorder === recorder) {
            this.recorder = null;
            if (!this.stopping) {  // not stop(): the browser's
              save(blob, 'phstudio.webm');
              notice(`the browser stopped the recording (${why ?? 'stopped outside the studio'}): recorded ${((performance.now() - started) / 1000).toFixed(1)} s of video (${blob.size} bytes): phstudio.webm`);
            }
          }
          resolve(blob);
        };
      });
      recorder.start(250);  // a chunk every 250 ms: a long recording is not held in one piece
      this.recorder = recorder, this.started = started;
      notice(`recording the canvas as WebM (${type}, ${fps} fps)`);
    },
    // Resolves to the Blob (type video/webm); download: handed to the user as phstudio.webm.
    async stop(download = true) {
      if (!this.recorder) throw new Error('not recording a video');
      const recorder = this.recorder, seconds = (performance.now() - this.started) / 1000;
      this.stopping = true;
      if (recorder.state !== 'inactive') recorder.stop();
      recorder.stream.getTracks().forEach((t) => t.stop());
      const blob = await this.done;
      this.recorder = null;
      if (download) save(blob, 'phstudio.webm');
      notice(`recorded ${seconds.toFixed(1)} s of video (${blob.size} bytes)` + (download ? ': phstudio.webm' : ''));
      return blob;
    },
  };
  // A blob handed to the user as a download (the logs, the screenshot, the WebM).
  function save(blob, name) {
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = name;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 60000);
  }

  // A paste into the page (Ctrl+V, or Ctrl+Shift+V: Paste camera) is the one time a page may read the
  // system's clipboard: its text becomes the studio's (app/web_main.cpp), before the studio's next frame.
  document.addEventListener('paste', (e) => {
    const text = e.clipboardData?.getData('text/plain');
    if (typeof text === 'string' && window.phstudio) window.phstudio.setClipboard(text);
  });

  // Loading a scene file: the File menu's picker, or a file dropped on the page.
  const picker = document.createElement('input');
  picker.type = 'file';
  picker.id = 'phstudio-file';
  picker.accept = '.json,application/json';
  picker.hidden = true;
  document.body.appendChild(picker);
  function loadFile(file) {
    if (!file) return;
    file.text().then((text) => {
      try {
        window.phstudio.loadScene(text, file.name);
      } catch (e) {
        console.info('phstudio: ' + e.message);  // the studio's status bar shows it too
      }
    });
  }
  picker.addEventListener('change', () => {
    loadFile(picker.files[0]);
    picker.value = '';
  });
  canvas.addEventListener('dragover', (e) => e.preventDefault());
  canvas.addEventListener('drop', (e) => {
    e.preventDefault();
    loadFile(e.dataTransfer.files[0]);
  });

  // The studio's shortcuts are not the browser's (Ctrl+S would save the page, F1 open help).
  window.addEventListener('keydown', (e) => {
    const mod = e.ctrlKey || e.metaKey;
    if ((mod && ['s', 'z', 'y'].includes(e.key.toLowerCase())) || e.key === 'F1' || e.key === 'F12') e.preventDefault();
    if (mod && e.shiftKey && e.key.toLowerCase() === 'c') e.preventDefault();  // Copy camera, not the browser's inspector (Ctrl+Shift+V pastes: kept)
  }, true);
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());

  // The wheel. Emscripten 3.1.6's GLFW emulation hands the browser's raw deltaY to the scroll callback
  // as notches, reversed: one pixel-mode notch (100) zoomed by 0.88^100. The page turns each wheel event
  // into notches instead (up, towards the scene, > 0): a notch is 100 pixels, 3 lines or a page; a
  // pinch on a trackpad (Ctrl + wheel, in pixels) scales the view by e^(-deltaY/100), as the browser's
  // own page zoom would; one event counts as at most one notch (app/web_main.cpp), and the studio
  // bounds a frame's again (ui/camera.hpp). The cursor is moved to the event first: zoom goes there.
  const ZOOM_PER_NOTCH = 0.88;
  function wheelNotches(e) {
    if (e.ctrlKey && e.deltaMode === 0) return -e.deltaY / 100 / Math.log(1 / ZOOM_PER_NOTCH);
    return -e.deltaY / (e.deltaMode === 1 ? 3 : e.deltaMode === 2 ? 1 : 100);
  }
  function wheelTo(n, at) {
    if (!window.phstudio || !Number.isFinite(n) || n === 0) return;
    canvas.dispatchEvent(new MouseEvent('mousemove', { bubbles: true, cancelable: true, clientX: at.clientX, clientY: at.clientY, buttons: 0 }));
    Module._phstudio_wheel(Math.max(-1, Math.min(1, n)));
  }
  window.addEventListener('wheel', (e) => {
    if (e.target !== canvas) return;
    e.preventDefault();  // and no page zoom on Ctrl + wheel
    e.stopPropagation();
    wheelTo(wheelNotches(e), e);
  }, { capture: true, passive: false });

  // Touch. Emscripten 3.1.6's GLFW emulation presses the button on a touch but never moves the cursor,
  // so touches become the mouse events it does follow: one finger is the left button (drag a point,
  // an obstacle, the target, or orbit; a tap without motion never orbits: ui/camera.hpp's dead zone),
  // two fingers pinch to zoom towards their midpoint, the view scaling with their spread. Listening on the
  // window in the capture phase keeps the emulation's own touch handlers from seeing them.
  let pinch = null;
  const mouse = (type, t, buttons) => canvas.dispatchEvent(new MouseEvent(type, {
    bubbles: true, cancelable: true, clientX: t.clientX, clientY: t.clientY, screenX: t.screenX, screenY: t.screenY, button: 0, buttons,
  }));
  const spread = (ts) => Math.hypot(ts[0].clientX - ts[1].clientX, ts[0].clientY - ts[1].clientY);
  function onTouch(e) {
    if (e.target !== canvas) return;
    e.preventDefault();
    e.stopPropagation();
    const ts = e.touches;
    if (e.type === 'touchstart' && ts.length === 1) {
      mouse('mousemove', ts[0], 0);
      mouse('mousedown', ts[0], 1);
    } else if (e.type === 'touchstart' && ts.length === 2) {
      mouse('mouseup', e.changedTouches[0], 0);  // the second finger ends the one-finger drag
      pinch = spread(ts);
    } else if (e.type === 'touchmove' && ts.length === 1 && pinch === null) {
      mouse('mousemove', ts[0], 1);
    } else if (e.type === 'touchmove' && ts.length === 2 && pinch !== null) {
      const d = spread(ts), mid = { clientX: (ts[0].clientX + ts[1].clientX) / 2, clientY: (ts[0].clientY + ts[1].clientY) / 2 };
      if (d > 0 && pinch > 0) {  // the distance divides by the spread's ratio: 0.88^n = pinch / d
        const n = Math.log(d / pinch) / Math.log(1 / ZOOM_PER_NOTCH);
        const step = Math.max(-1, Math.min(1, n));
        wheelTo(step, mid);
        pinch *= Math.pow(1 / ZOOM_PER_NOTCH, step);  // what one event could not take waits for the next
      } else {
        pinch = d;
      }
    } else if (e.type === 'touchend' || e.type === 'touchcancel') {
      if (ts.length === 0 && pinch === null) mouse('mouseup', e.changedTouches[0], 0);
      if (ts.length === 0) pinch = null;
    }
  }
  for (const type of ['touchstart', 'touchmove', 'touchend', 'touchcancel']) window.addEventListener(type, onTouch, { capture: true, passive: false });

  // A button released outside the canvas (or the window) still ends the drag: the emulation listens
  // for mouseup on the canvas only.
  window.addEventListener('mouseup', (e) => {
    if (e.target === canvas) return;
    canvas.dispatchEvent(new MouseEvent('mouseup', { bubbles: true, cancelable: true, clientX: e.clientX, clientY: e.clientY, button: e.button, buttons: e.buttons }));
  }, true);

  const initial = presetOfHash();
  window.Module = {
    canvas,
    arguments: initial ? [initial] : [],
    print: (text) => console.log(text),
    printErr: (text) => console.error(text),
    setStatus: (text) => { if (text) show(text); },
    onAbort: (what) => show('PH Shape Studio stopped: ' + what + '\nReload the page to start again.'),
    onRuntimeInitialized() {
      status.hidden = true;
      canvas.focus();
      const call = (f, text) => withString(text, f);
      window.phstudio = {
        // The state as a JSON string: length, prescribed_length, control_points, energy, scene, ...
        state: () => Module.UTF8ToString(Module._phstudio_state()),
        // Loads a scene (JSON text or an object); throws an Error naming the problem, keeping the scene.
        loadScene(json, name) {
          const text = jsonText(json, 'loadScene');
          const why = withString(String(name || 'scene.json'), (n) => call((t) => Module.UTF8ToString(Module._phstudio_load_scene(t, n)), text));
          if (why) throw new Error(why);
        },
        // Opens a shipped preset by name ("finger_two"); throws if there is none.
        openPreset(name) {
          const why = call((p) => Module.UTF8ToString(Module._phstudio_open_preset(p)), String(name));
          if (why) throw new Error(why);
        },
        presets: () => JSON.parse(Module.UTF8ToString(Module._phstudio_presets())),
        // The studio's clipboard (File > Copy camera writes it, Paste camera reads it), and setting it.
        clipboard: () => Module.UTF8ToString(Module._phstudio_clipboard()),
        setClipboard(text) { call((p) => Module._phstudio_set_clipboard(p), String(text)); },
        // File > Export video (WebM): records the canvas (the run playing) until stopVideo, which
        // resolves to the Blob and downloads it as phstudio.webm unless {download: false}.
        recordVideo({ fps = 30 } = {}) { video.start(fps); },
        stopVideo({ download = true } = {}) { return video.stop(download); },
        recordingVideo: () => video.recording(),
        // A screenshot (F12) at 1, 2 or 4 times the canvas's pixels, downloaded as phstudio.png after the next frame.
        screenshot({ scale = 1, transparent = false } = {}) {
          if (![1, 2, 4].includes(scale)) throw new Error(`screenshot: the scale must be 1, 2 or 4, got ${scale}`);
          const why = Module.UTF8ToString(Module._phstudio_screenshot(scale, transparent ? 1 : 0));
          if (why) throw new Error(why);
        },
        // Runs phstudio --script actions at once ([{"action": "play", "steps": 50}, ...]); throws on failure.
        // All or nothing: when an action fails, none of the script is kept.
        script(actions) {
          const text = jsonText(actions, 'script');
          const why = call((p) => Module.UTF8ToString(Module._phstudio_script(p)), text);
          if (why) throw new Error(why);
        },
      };
      window.dispatchEvent(new Event('phstudio-ready'));
    },
  };

  // A link to another preset on an open page.
  window.addEventListener('hashchange', () => {
    const name = presetOfHash();
    if (!name || !window.phstudio) return;
    try {
      window.phstudio.openPreset(name);
    } catch (e) {
      console.info('phstudio: ' + e.message);
    }
  });

  if (!document.createElement('canvas').getContext('webgl2'))
    show('PH Shape Studio needs WebGL2, which this browser does not offer.');
})();
