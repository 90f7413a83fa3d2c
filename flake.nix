{
  description = "bevy_ocean: a real-time, physically based FFT ocean for Bevy";

  # `nix develop` gives a shell with the pinned Rust toolchain, pkg-config, the Vulkan loader,
  # Mesa (lavapipe, the software Vulkan driver, for machines without a GPU), Wayland, xkbcommon
  # and the X11 libraries, with the library path set for winit and wgpu:
  #
  #   nix develop -c cargo run --release --example demo
  #   nix develop -c cargo test
  inputs = {
    nixpkgs.url = "github:NixOS/nixpkgs/nixos-unstable";
    rust-overlay = {
      url = "github:oxalica/rust-overlay";
      inputs.nixpkgs.follows = "nixpkgs";
    };
  };

  outputs = { self, nixpkgs, rust-overlay }:
    let
      systems = [ "x86_64-linux" "aarch64-linux" ];
      forEachSystem = f: nixpkgs.lib.genAttrs systems (system:
        f (import nixpkgs {
          inherit system;
          overlays = [ rust-overlay.overlays.default ];
        }));
    in
    {
      devShells = forEachSystem (pkgs:
        let
          # Bevy 0.19.1 and bevy_egui 0.40–0.42 build with rustc 1.95 (the project's pinned toolchain).
          rust = pkgs.rust-bin.stable."1.95.0".default.override {
            extensions = [ "rust-src" "clippy" "rustfmt" ];
          };
          # Loaded at run time (dlopen) by winit and wgpu.
          runtimeLibs = with pkgs; [
            vulkan-loader
            wayland
            libxkbcommon
            libGL
            xorg.libX11
            xorg.libXcursor
            xorg.libXi
            xorg.libXrandr
          ];
          lavapipeIcd = "${pkgs.mesa}/share/vulkan/icd.d/lvp_icd.${pkgs.stdenv.hostPlatform.uname.processor}.json";
        in
        {
          default = pkgs.mkShell {
            packages = [ rust pkgs.pkg-config pkgs.vulkan-tools pkgs.mesa ];
            buildInputs = runtimeLibs;
            LD_LIBRARY_PATH = pkgs.lib.makeLibraryPath runtimeLibs;
            # Adds lavapipe next to the system's drivers (a real GPU, e.g. NixOS's
            # /run/opengl-driver, stays first choice): GPU tests run on a machine without a GPU.
            VK_ADD_DRIVER_FILES = lavapipeIcd;
          };
        });

      formatter = forEachSystem (pkgs: pkgs.nixpkgs-fmt);
    };
}
