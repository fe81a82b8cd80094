(function () {
  function panes(section) {
    var figs = section.querySelectorAll('figure.flippable');
    return figs.length === 2 ? figs : null;
  }
  function flip(section) {
    var f = panes(section);
    if (!f) return false;
    var a = f[0].querySelector('img'), b = f[1].querySelector('img');
    var ca = f[0].querySelector('.label'), cb = f[1].querySelector('.label');
    var src = a.src; a.src = b.src; b.src = src;
    var t = ca.textContent; ca.textContent = cb.textContent; cb.textContent = t;
    section.dataset.flipped = section.dataset.flipped === '1' ? '0' : '1';
    return true;
  }
  var sections = Array.prototype.slice.call(document.querySelectorAll('section.frame'));
  sections.forEach(function (s) {
    var button = s.querySelector('button.flip');
    if (button) button.addEventListener('click', function () { flip(s); });
    var f = panes(s);
    if (f) {
      var img = f[0].querySelector('img');
      img.addEventListener('mouseenter', function () { flip(s); });
      img.addEventListener('mouseleave', function () { flip(s); });
    }
  });
  document.addEventListener('keydown', function (e) {
    if (e.key === 'f' || e.key === 'F') sections.forEach(flip);
  });
  function selftest() {
    var problems = [];
    sections.forEach(function (s) {
      var f = panes(s);
      if (!f) return;
      var first = f[0].querySelector('img').src, second = f[1].querySelector('img').src;
      flip(s);
      if (f[0].querySelector('img').src !== second || f[1].querySelector('img').src !== first)
        problems.push(s.id + ': flip did not swap the images');
      flip(s);
      if (f[0].querySelector('img').src !== first) problems.push(s.id + ': flip back failed');
    });
    return problems.length ? 'failed: ' + problems.join('; ') : 'ok';
  }
  window.addEventListener('load', function () {
    // Small frames are shown enlarged by an integer factor, pixels kept sharp.
    Array.prototype.forEach.call(document.images, function (i) {
      if (i.naturalWidth > 0 && i.naturalWidth < 320)
        i.style.width = (i.naturalWidth * Math.ceil(320 / i.naturalWidth)) + 'px';
    });
    var status = document.getElementById('vitreo-status');
    var imgs = Array.prototype.slice.call(document.images);
    var broken = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
    var errors = window.vitreoErrors || [];
    status.dataset.images = String(imgs.length);
    status.dataset.broken = String(broken.length);
    status.dataset.errors = String(errors.length);
    if (location.search.indexOf('selftest') >= 0) status.dataset.selftest = selftest();
    status.dataset.state = broken.length || errors.length ? 'error' : 'ok';
    status.textContent = imgs.length + ' images loaded, ' + broken.length + ' broken, ' +
                         errors.length + ' script errors' + (errors.length ? ': ' + errors.join('; ') : '');
  });
})();
